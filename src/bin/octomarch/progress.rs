//! Progress bars for long work, drawn on a terminal only: never in `--json` runs and never when
//! stderr is redirected (a log file or a scheduler's output gets plain lines or nothing).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Whether a bar would be drawn for a run with `json` output.
pub fn shown(json: bool) -> bool {
    !json && std::io::stderr().is_terminal()
}

/// A bar over `len` steps labelled `what`, with the rate and the time left; hidden where
/// [`shown`] says no.
pub fn bar(len: u64, what: &str, json: bool) -> ProgressBar {
    if !shown(json) {
        return ProgressBar::hidden();
    }
    let style = ProgressStyle::with_template("{msg} [{bar:32}] {pos}/{len} ({elapsed} so far, ETA {eta})")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    ProgressBar::new(len).with_style(style).with_message(what.to_string())
}

/// A spinner with the elapsed time for work of unknown length (`what`), ticking on its own
/// thread; hidden where [`shown`] says no.
pub fn spinner(what: &str, json: bool) -> ProgressBar {
    if !shown(json) {
        return ProgressBar::hidden();
    }
    let style = ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
        .unwrap_or_else(|_| ProgressStyle::default_spinner());
    let s = ProgressBar::new_spinner().with_style(style).with_message(what.to_string());
    s.enable_steady_tick(std::time::Duration::from_millis(120));
    s
}
