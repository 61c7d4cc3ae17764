//! The causes of an error worth showing under its message, shared by every front end.
//!
//! Library errors write their source into their own message (`f.pcd: cannot read: No such file
//! or directory (os error 2)`) and also return it from `source()`, so printing the whole chain
//! showed the operating system's reason twice. The CLI, the web API, the Python package and the
//! ROS nodes print errors through [`causes`] (one cause per line) or [`one_line`] (for JSON and
//! log lines), so they all show the same text, each part once.

use std::error::Error;

/// The causes of `err` to show under its message, outermost first: each whose text is not
/// already part of the message or of a cause kept before it.
pub fn causes(err: &dyn Error) -> Vec<String> {
    let mut shown = err.to_string();
    let mut kept = Vec::new();
    let mut next = err.source();
    while let Some(cause) = next {
        let text = cause.to_string();
        if !shown.contains(&text) {
            shown.push('\n');
            shown.push_str(&text);
            kept.push(text);
        }
        next = cause.source();
    }
    kept
}

/// `err` and the causes [`causes`] keeps as one line: `message: cause: cause`.
pub fn one_line(err: &dyn Error) -> String {
    let mut line = err.to_string();
    for cause in causes(err) {
        line.push_str(": ");
        line.push_str(&cause);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fmt;

    /// An error that writes its source into its message, as the library errors do, or not.
    #[derive(Debug)]
    struct Wrap {
        what: &'static str,
        quote_source: bool,
        source: Box<dyn Error + Send + Sync>,
    }

    impl fmt::Display for Wrap {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            if self.quote_source {
                write!(f, "{}: {}", self.what, self.source)
            } else {
                f.write_str(self.what)
            }
        }
    }

    impl Error for Wrap {
        fn source(&self) -> Option<&(dyn Error + 'static)> {
            Some(self.source.as_ref())
        }
    }

    fn wrap(
        what: &'static str,
        quote_source: bool,
        source: impl Error + Send + Sync + 'static,
    ) -> Wrap {
        Wrap {
            what,
            quote_source,
            source: Box::new(source),
        }
    }

    #[test]
    fn a_cause_already_in_the_message_or_an_earlier_cause_is_left_out() {
        let os = std::io::Error::from(std::io::ErrorKind::NotFound);
        let reason = os.to_string();
        // the scene -> "f.pcd: cannot read: <reason>" -> <reason>
        let err = wrap("the scene", false, wrap("f.pcd: cannot read", true, os));
        assert_eq!(causes(&err), vec![format!("f.pcd: cannot read: {reason}")]);
        assert_eq!(
            one_line(&err),
            format!("the scene: f.pcd: cannot read: {reason}")
        );
        // the message itself quotes every cause: nothing more to show
        let err = wrap(
            "model.tgm",
            true,
            wrap("bad header", true, std::io::Error::other("eof")),
        );
        assert_eq!(causes(&err), Vec::<String>::new());
        assert_eq!(one_line(&err), "model.tgm: bad header: eof");
    }

    #[test]
    fn causes_of_their_own_are_all_shown_in_order() {
        let err = wrap(
            "writing x",
            false,
            wrap("flushing", false, std::io::Error::other("disk on fire")),
        );
        assert_eq!(causes(&err), vec!["flushing", "disk on fire"]);
        assert_eq!(one_line(&err), "writing x: flushing: disk on fire");
        assert_eq!(one_line(&std::io::Error::other("alone")), "alone");
    }
}
