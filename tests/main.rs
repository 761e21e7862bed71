mod architecture;
mod episode;
mod reliability;
mod sim;
mod study;
mod worlds;
