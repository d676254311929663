//! The command line's progress display: a bar on a terminal, a line every tenth of the work
//! otherwise (a log, a batch job), nothing with `--quiet`.

use std::io::IsTerminal;

use pcsph::progress::Progress;

/// Progress of a command's frames on stderr.
pub struct FrameProgress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    last_tenth: usize,
    quiet: bool,
}

impl FrameProgress {
    /// A display for the terminal, or none when `quiet`.
    pub fn new(quiet: bool) -> Self {
        FrameProgress {
            bar: None,
            total: 0,
            last_tenth: 0,
            quiet,
        }
    }
}

impl Progress for FrameProgress {
    fn start(&mut self, total: usize) {
        self.finish();
        self.total = total;
        self.last_tenth = 0;
        self.bar = (!self.quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} frame {pos}/{len} {msg} eta {eta}",
                )
                .expect("valid template"),
            );
            b
        });
    }

    fn update(&mut self, done: usize, status: &str) {
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(status.to_string());
        } else if !self.quiet {
            let tenth = 10 * done / self.total.max(1);
            if tenth > self.last_tenth || done == 0 {
                self.last_tenth = tenth;
                eprintln!("frame {done}/{} {status}", self.total);
            }
        }
    }

    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Drop for FrameProgress {
    fn drop(&mut self) {
        self.finish();
    }
}
