//! helmsman-los — see the crate README. (API in progress.)
