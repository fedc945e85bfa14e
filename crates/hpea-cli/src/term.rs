//! Everything the binary prints, to stdout or stderr, goes through here (issue 24, item 5):
//! `print!` and `eprint!` panic when the write fails (exit status 101, `2>/dev/full`), and a
//! closed stdout (`>&-`) swallows every result silently, since Rust's runtime reopens a closed
//! standard stream on `/dev/null` before `main`. Here a failed write to stdout is an output
//! failure (exit status 1), a closed stdout is refused before the command runs, and a failed
//! write to stderr is dropped (there is nowhere left to say it; the exit status still tells).
//!
//! The text is also made safe for a terminal (issue 24, item 11): names from user files (a
//! scenario's name, a URDF link, a region) may hold control characters, and an `ESC [31m`
//! written raw turns the terminal red (or a `\r` overwrites a verdict). Every control
//! character but newline and tab is written as its `\u001b` escape instead, the form JSON
//! uses, so a JSON document on stdout stays valid and decodes to the same text.

use std::borrow::Cow;
use std::io::Write;

use crate::Failure;

/// Exit status when stdout is a pipe that was closed early (`hpea ... | head`): 128 + SIGPIPE,
/// what a shell tool killed by the signal would report; nothing is printed.
const CLOSED_PIPE_STATUS: u8 = 141;

/// `text` with every control character (Unicode category Cc: C0, DEL, C1) other than `\n`
/// and `\t` written as `\uXXXX`; unchanged (borrowed) when it has none.
pub(crate) fn escape_controls(text: &str) -> Cow<'_, str> {
    let escaped = |c: char| c.is_control() && c != '\n' && c != '\t';
    if !text.chars().any(escaped) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if escaped(c) {
            // Every Cc character is below U+00A0: four hex digits always suffice.
            out.push_str(&format!("\\u{:04x}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// Writes to stdout, control characters escaped. A closed pipe ends the run quietly with
/// [`CLOSED_PIPE_STATUS`]; any other write error (a full disk, `> /dev/full`) is an output
/// failure (exit status 1).
pub(crate) fn write_stdout(args: std::fmt::Arguments) -> Result<(), Failure> {
    let text = std::fmt::format(args);
    std::io::stdout()
        .lock()
        .write_all(escape_controls(&text).as_bytes())
        .map_err(stdout_failure)
}

/// Writes what is still buffered to stdout ([`write_stdout`]'s errors).
pub(crate) fn flush_stdout() -> Result<(), Failure> {
    std::io::stdout().flush().map_err(stdout_failure)
}

/// Writes to stderr, control characters escaped; a failed write is dropped: stderr is where
/// failures are told, so one there cannot be told, and the exit status stays the run's.
pub(crate) fn write_stderr(args: std::fmt::Arguments) {
    let text = std::fmt::format(args);
    let _ = std::io::stderr()
        .lock()
        .write_all(escape_controls(&text).as_bytes());
}

fn stdout_failure(e: std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Failure::quiet(CLOSED_PIPE_STATUS)
    } else {
        Failure::output(format!("cannot write to stdout: {e}"))
    }
}

/// The refusal of a run whose stdout was closed when it started (`>&-`), or `None`.
pub(crate) fn closed_stdout() -> Option<Failure> {
    probe::stdout_was_closed().then(|| {
        Failure::output(
            "cannot write to stdout: it is closed (`>&-`); redirect it to a file or to /dev/null instead",
        )
    })
}

#[cfg(target_os = "linux")]
mod probe {
    //! Whether stdout was closed when the process started. By `main` it is too late to ask:
    //! the runtime has opened `/dev/null` on a closed descriptor 0, 1 or 2, so writes to it
    //! succeed. A function in `.init_array` runs before the runtime does (the C library
    //! calls those before `main`, and Rust's runtime starts in `main`).
    use std::sync::atomic::{AtomicBool, Ordering};

    static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

    extern "C" fn probe_stdout() {
        // SAFETY: F_GETFD only asks for the flags of descriptor 1; it fails (EBADF) when the
        // descriptor is not open and changes nothing either way.
        let closed = unsafe { libc::fcntl(libc::STDOUT_FILENO, libc::F_GETFD) } == -1;
        STDOUT_CLOSED.store(closed, Ordering::Relaxed);
    }

    #[used]
    #[link_section = ".init_array"]
    static PROBE_STDOUT: extern "C" fn() = probe_stdout;

    pub(super) fn stdout_was_closed() -> bool {
        STDOUT_CLOSED.load(Ordering::Relaxed)
    }
}

#[cfg(not(target_os = "linux"))]
mod probe {
    //! Elsewhere a closed stdout is not detected (the runtime's `/dev/null` takes the output).
    pub(super) fn stdout_was_closed() -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::escape_controls;

    #[test]
    fn control_characters_are_escaped_and_other_text_is_kept() {
        assert_eq!(
            escape_controls("a\u{1b}[31mred\0\r\u{7f}\u{9b}é\n\tb"),
            "a\\u001b[31mred\\u0000\\u000d\\u007f\\u009bé\n\tb"
        );
        assert!(matches!(
            escape_controls("plain\ttext\n"),
            std::borrow::Cow::Borrowed(_)
        ));
    }
}
