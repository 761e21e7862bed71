mod episode;
mod reliability;
mod sim;
