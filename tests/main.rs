mod episode;
mod sim;
mod study;
