//! Standard output and error that fail like a command-line tool's, never
//! with a panic: `println!` on a closed pipe (`... | head -3`) or a full
//! device (`> /dev/full`) panics inside the standard library. [`guard`]
//! silences those panics' messages; [`outcome`] turns a caught one into an
//! exit status:
//!
//! - stdout a closed pipe: no message, exit status 141 (128 + SIGPIPE, what
//!   a shell reports for a tool the pipe's reader left behind);
//! - any other failure to print (a full disk): one line on stderr where it
//!   can still be written, exit status 1.
//!
//! The panic unwinds, so the temporary files of an unfinished output are
//! removed by their drops on the way out.

use std::io::Write;
use std::process::ExitCode;

/// Exit status when stdout's reader went away (128 + SIGPIPE).
pub const EXIT_BROKEN_PIPE: u8 = 141;

/// The message of a print panic of the standard library, if `payload` is one.
fn print_failure(payload: &(dyn std::any::Any + Send)) -> Option<&str> {
    let text = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())?;
    text.starts_with("failed printing to std").then_some(text)
}

/// Installs the panic hook that keeps print failures quiet (every other
/// panic is reported as before).
pub fn guard() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if print_failure(info.payload()).is_none() {
            default(info);
        }
    }));
}

/// The exit status for a caught panic: print failures as the module says,
/// anything else resumes the panic.
pub fn outcome(payload: Box<dyn std::any::Any + Send>) -> ExitCode {
    let Some(text) = print_failure(payload.as_ref()) else {
        std::panic::resume_unwind(payload)
    };
    if text.starts_with("failed printing to stdout") && text.contains("Broken pipe") {
        return ExitCode::from(EXIT_BROKEN_PIPE);
    }
    error_line(&format!("cannot write the output: {text}"));
    ExitCode::FAILURE
}

/// `error: TEXT` on stderr, control characters escaped; ignored where
/// stderr itself cannot be written.
pub fn error_line(text: &str) {
    let _ = writeln!(
        std::io::stderr(),
        "error: {}",
        compliance_sim::text::escape(text)
    );
}

/// `warning: TEXT` on stderr, as [`error_line`] writes errors.
pub fn warning_line(text: &str) {
    let _ = writeln!(
        std::io::stderr(),
        "warning: {}",
        compliance_sim::text::escape(text)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn print_failures_are_told_from_other_panics() {
        let pipe: Box<dyn std::any::Any + Send> =
            Box::new("failed printing to stdout: Broken pipe (os error 32)".to_string());
        assert!(print_failure(pipe.as_ref()).is_some());
        assert_eq!(
            format!("{:?}", outcome(pipe)),
            format!("{:?}", ExitCode::from(EXIT_BROKEN_PIPE))
        );
        let full: Box<dyn std::any::Any + Send> =
            Box::new("failed printing to stderr: No space left on device".to_string());
        assert_eq!(
            format!("{:?}", outcome(full)),
            format!("{:?}", ExitCode::FAILURE)
        );
        let other: Box<dyn std::any::Any + Send> = Box::new("index out of bounds");
        assert!(print_failure(other.as_ref()).is_none());
    }
}
