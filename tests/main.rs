mod architecture;
mod completeness;
mod episode;
mod plugins;
mod reliability;
mod sim;
mod study;
mod worlds;
