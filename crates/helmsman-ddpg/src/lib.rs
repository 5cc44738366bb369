//! helmsman-ddpg — see the crate README. (API in progress.)
