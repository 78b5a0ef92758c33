//! Error messages of bounded length, whatever the input they quote.

/// The longest error message the domains' readers give, in characters: a message that would
/// be longer (it quotes a huge token, a long line, a long JSON string) keeps its start and its
/// end, which say what was wrong and where, and says how long it was.
pub const MAX_MESSAGE_CHARS: usize = 1_000;

/// `message` itself, or its first 600 and last 200 characters around the count of what was
/// left out, when it is longer than [`MAX_MESSAGE_CHARS`].
///
/// ```
/// use tracesynth_engine::{bounded_message, MAX_MESSAGE_CHARS};
/// assert_eq!(bounded_message("short".into()), "short");
/// let long = bounded_message(format!("found {:?} at line 1", "x".repeat(1_000_000)));
/// assert!(long.chars().count() <= MAX_MESSAGE_CHARS && long.ends_with("at line 1"));
/// assert!(long.contains("... (1000018 characters in all) ..."));
/// ```
pub fn bounded_message(message: String) -> String {
    const HEAD: usize = 600;
    const TAIL: usize = 200;
    let chars = message.chars().count();
    if chars <= MAX_MESSAGE_CHARS {
        return message;
    }
    let head: String = message.chars().take(HEAD).collect();
    let tail: String = message.chars().skip(chars - TAIL).collect();
    format!("{head}... ({chars} characters in all) ...{tail}")
}
