//! The binary's progress display for studies: an indicatif bar on a terminal, plain lines
//! every ~10 % otherwise, fed by the library's [`StudyProgress`] events.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::exit::errln;
use prrtc::study::sweep::{ProgressSink, StudyProgress};

struct State {
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
}

/// A sink that draws study progress on stderr.
pub fn stderr_sink() -> ProgressSink {
    labelled_sink("study")
}

/// A sink that draws progress on stderr, its plain lines starting with `label:`.
pub fn labelled_sink(label: &'static str) -> ProgressSink {
    let state = Mutex::new(State {
        bar: None,
        start: Instant::now(),
    });
    ProgressSink(Arc::new(move |p: &StudyProgress| {
        let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
        match p {
            StudyProgress::Note(msg) => {
                // a failed write is remembered for the exit code (3)
                let _ = errln!("{label}: {msg}");
            }
            StudyProgress::Started { total } => {
                st.start = Instant::now();
                st.bar = std::io::stderr().is_terminal().then(|| {
                    let b = indicatif::ProgressBar::new(*total as u64);
                    if let Ok(s) = indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:40}] {pos}/{len} episodes, ETA {eta} {msg}",
                    ) {
                        b.set_style(s.progress_chars("=>-"));
                    }
                    b
                });
            }
            StudyProgress::Episode { done, total } => {
                if let Some(b) = &st.bar {
                    b.inc(1);
                } else {
                    let (d, total) = (*done, *total);
                    // a line each time another tenth is done (at most 10 lines, also for
                    // fewer than 20 episodes), and at the end
                    let tenth = |k: usize| k * 10 / total.max(1);
                    if d == total || (d > 0 && tenth(d) > tenth(d - 1)) {
                        let el = st.start.elapsed().as_secs_f64();
                        let eta = el / d as f64 * (total - d) as f64;
                        let _ = errln!(
                            "{label}: {d}/{total} episodes ({:.0} %), {el:.1} s elapsed, ETA {eta:.0} s",
                            100.0 * d as f64 / total as f64
                        );
                    }
                }
            }
            StudyProgress::Finished => {
                if let Some(b) = st.bar.take() {
                    b.finish();
                }
            }
        }
    }))
}
