mod architecture;
mod episode;
mod plugins;
mod reliability;
mod sim;
mod study;
mod worlds;
