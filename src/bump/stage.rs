//! The bump stages a draw runs after its base colours (filled in below).
