//! Which rudder actuator a model simulates: MSS's rate-limited servo (the default and
//! the authority) or the thesis's appendix form without a rate limit.
//!
//! ```
//! use helmsman_vessel::{RudderActuator, Tanker, VesselModel};
//! let mss = Tanker::new();
//! let thesis = Tanker::new().with_actuator(RudderActuator::Unlimited);
//! assert!((mss.rudder_rate_limit() - 2.33f64.to_radians()).abs() < 1e-15);
//! assert_eq!(thesis.rudder_rate_limit(), f64::INFINITY);
//! ```

/// The rudder actuator of a vessel model.
///
/// Both saturate the command at the model's angle limit and follow it with the unit-gain
/// first-order lag δ̇ = δ_c − δ (time constant 1 s). They differ only in the rate:
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RudderActuator {
    /// MSS's servo (`mariner.m`, `tanker.m`, `container.m`): |δ̇| saturated at the
    /// model's rate limit (Mariner 5 °/s, Tanker 2.33 °/s, Container 10 °/s). Default.
    #[default]
    Mss,
    /// The rudder of the thesis's appendix (eqs. A.12, A.17, A.27): δ̇ = δ_c − δ with
    /// no rate limit. Not MSS: an option for comparing with the thesis's numbers.
    Unlimited,
}

impl RudderActuator {
    /// The rate limit this actuator applies, rad/s, for a model whose MSS limit is
    /// `mss` (rad/s): `mss`, or infinity without a limit.
    #[must_use]
    pub fn rate_limit(self, mss: f64) -> f64 {
        match self {
            Self::Mss => mss,
            Self::Unlimited => f64::INFINITY,
        }
    }

    /// The name in configuration files: `mss`, `unlimited`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Mss => "mss",
            Self::Unlimited => "unlimited",
        }
    }
}
