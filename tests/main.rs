mod episode;
mod sim;
