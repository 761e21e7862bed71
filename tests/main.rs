mod episode;
mod sim;
mod worlds;
