//! Fuzzes the world loader: any bytes must give `Ok` or a clear error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Err(e) = prrtc::world::World::from_ron_named(&text, "fuzz.ron") {
        assert!(e.to_string().starts_with("fuzz.ron"));
    }
});
