//! helmsman-rl — see the crate README. (API in progress.)
