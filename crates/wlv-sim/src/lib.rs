//! Placeholder: see the issue tracker. Nothing here yet.
