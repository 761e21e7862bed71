mod episode;
mod reliability;
mod sim;
mod worlds;
