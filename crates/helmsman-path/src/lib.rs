//! helmsman-path — see the crate README. (API in progress.)
