//! Choices a request makes by name (a scheme, a theory, a density): each type lists its
//! values once, with the name a user types and a line of help, so that every front end
//! (the command line, the Python package) reads and lists them the same way.

/// A closed set of named values.
pub trait Named: Copy + Sized + 'static {
    /// Every value, in the order help lists them.
    const ALL: &'static [Self];

    /// The name a user types and outputs print.
    fn name(self) -> &'static str;

    /// One line on what the value means.
    fn help(self) -> &'static str;

    /// The value named `name`, if any.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == name)
    }

    /// Every name, comma-separated (for messages that list them).
    fn names() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
        names.join(", ")
    }
}
