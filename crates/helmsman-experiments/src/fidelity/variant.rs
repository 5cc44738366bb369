//! The declared protocol variants: each axis is one thing the thesis leaves open (or
//! states in a way the project did not follow), each value a hypothesis with the thesis
//! text that suggests it. A [`Variant`] picks one value per axis; [`Variant::all`]
//! enumerates every combination in a fixed order.

use std::fmt;

/// Which LOS tuning steers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Tuning {
    /// `configs/los.toml`, the project's LOS row (Δ = 2.5 / 6 / 3 L_pp, identified
    /// Nomoto models).
    Shipped,
    /// `configs/los-thesis.toml`: Δ = 3 L_pp for every vessel and the Nomoto models the
    /// thesis prints (§3.1.1–3.1.2: "a lookahead distance Δ = 3 L_pp was chosen for all
    /// the vessels").
    Thesis,
}

/// The rudder's equation of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Rudder {
    /// MSS's servo with its rate limit (the project's default).
    Mss,
    /// The thesis's appendix rudder δ̇ = δ_c − δ without a rate limit (eqs. A.12, A.17,
    /// A.27).
    Unlimited,
}

/// Where a benchmark run starts (at the vessel's cruise state either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Start {
    /// The NED origin heading north, 355 m off Table 2's first leg and 126° off its
    /// direction (the project's single start; the thesis gives none).
    OriginNorth,
    /// On the first waypoint, heading along the path: Table 4's best DRL Mariner row
    /// (2174) is about the time the Mariner needs to sail Table 2's 16.7 km at cruise
    /// speed, which a run that starts off the path could not reach.
    FirstWaypoint,
}

/// When a straight-line (waypoint) tracker moves on to the next leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Switching {
    /// The project's rule: on passing the end waypoint's normal line, or within a circle
    /// of acceptance of 2 L_pp around it (`straight-line.toml`'s
    /// `acceptance_radius_lpp`).
    Circle,
    /// On passing the end waypoint's normal line only (eq. 2.42 with no switching rule
    /// stated: "switching from one line segment to another", §4.1.4).
    Normal,
    /// MSS's `LOSchi.m` / `ILOSpsi.m`: once the along-track distance left, d − x_e, is
    /// below R_switch = 2 L_pp, after that step's output.
    Mss,
}

/// Which sideslip the LOS law subtracts (eq. 3.10, ψ_d = χ_d − β).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sideslip {
    /// β of the ground-relative velocity: the crab angle, current included (the
    /// project's LOS, which then cancels a current exactly).
    Ground,
    /// β of the water-relative velocity (the hydrodynamic sideslip only): §4.1.4 compares
    /// DRL with "the Line-of-Sight algorithm without any current compensation", and its
    /// Fig. 31–33 show LOS off the path in a current.
    Water,
    /// No sideslip subtracted (ψ_d = χ_d, eq. 2.43 read as a heading command).
    None,
}

/// Which way the thesis's "0.9 m/s at 45°" flows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CurrentSense {
    /// Towards 45° (north-east), the project's reading.
    Towards,
    /// From 45° (towards 225°), the meteorological reading of "at 45°".
    From,
}

/// How the curved benchmark (Table 5) is steered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Steering {
    /// LOS on the spline itself (closest point, r_d = γ̇_p), the project's.
    Spline,
    /// Waypoint LOS on the straight legs between the Table 3 points, scored against the
    /// spline: §3.1.2 gives LOS only for straight lines ("the Line-of-Sight guidance
    /// algorithm discussed in Section 2.3.2"), and Table 5's LOS is 5–16× below the
    /// project's while its DRL rows are not.
    Chords,
}

/// The tanker's Table 2 path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TankerStraight {
    /// Table 2 as printed (the project's).
    Unscaled,
    /// Table 2 scaled by 2, as §4.1.5 says the tanker's waypoints were for the curved
    /// path ("the waypoints used for the Tanker vessel were scaled by a factor of 2").
    Doubled,
}

/// The per-step reward summed into Tables 4 and 5 (σ = b = 10 m, §3.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Reward {
    /// exp(−y_e²/(2σ²)): Fig. 21, centred on the path (the project's).
    Centred,
    /// exp(−(y_e − b)²/(2σ²)): eq. 3.14 as printed, centred b = 10 m to starboard.
    Offset,
    /// exp(−y_e²/(2σ)): eq. 3.16 as printed, σ not squared (a standard deviation of
    /// √10 m).
    Narrow,
}

/// How long a benchmark run lasts (it also ends at the end of the path).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TimeLimit {
    /// The project's 3000 s on Table 2, 6000 s on the spline.
    Project,
    /// 1000 steps of 1 s, the episode length of the thesis's training (§3.2.4, §4.1.1).
    Steps1000,
    /// Until the end of the path ([`PATH_END_CAP`] at most).
    PathEnd,
}

/// The longest run of [`TimeLimit::PathEnd`], s.
pub const PATH_END_CAP: f64 = 12_000.0;

macro_rules! names {
    ($t:ty { $($v:ident => $n:literal),+ $(,)? }) => {
        impl $t {
            /// Every value, the project's first.
            pub const ALL: &[Self] = &[$(Self::$v),+];
            /// The value's name in tables and labels.
            #[must_use]
            pub fn name(self) -> &'static str {
                match self { $(Self::$v => $n),+ }
            }
        }
    };
}

names!(Tuning { Shipped => "shipped", Thesis => "thesis" });
names!(Rudder { Mss => "mss", Unlimited => "unlimited" });
names!(Start { OriginNorth => "origin-north", FirstWaypoint => "first-waypoint" });
names!(Switching { Circle => "circle", Normal => "normal", Mss => "mss" });
names!(Sideslip { Ground => "ground", Water => "water", None => "none" });
names!(CurrentSense { Towards => "towards", From => "from" });
names!(Steering { Spline => "spline", Chords => "chords" });
names!(TankerStraight { Unscaled => "x1", Doubled => "x2" });
names!(Reward { Centred => "centred", Offset => "offset", Narrow => "narrow" });
names!(TimeLimit { Project => "project", Steps1000 => "1000-steps", PathEnd => "path-end" });

/// The axes' names, in the order of [`Variant::values`].
pub const AXES: [&str; 10] = [
    "tuning",
    "rudder",
    "start",
    "switching",
    "sideslip",
    "current",
    "steering",
    "tanker_table2",
    "reward",
    "time_limit",
];

/// One value per axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Variant {
    /// LOS tuning.
    pub tuning: Tuning,
    /// Rudder equation.
    pub rudder: Rudder,
    /// Start pose.
    pub start: Start,
    /// Leg switching on waypoint paths.
    pub switching: Switching,
    /// Sideslip subtracted by LOS.
    pub sideslip: Sideslip,
    /// Sense of the 0.9 m/s current.
    pub current: CurrentSense,
    /// Steering on the curved benchmark.
    pub steering: Steering,
    /// The tanker's Table 2 path.
    pub tanker_straight: TankerStraight,
    /// Reward summed.
    pub reward: Reward,
    /// Run length.
    pub time_limit: TimeLimit,
}

impl Variant {
    /// The project's own protocol: the shipped LOS row of Tables 4 and 5.
    pub const PROJECT: Self = Self {
        tuning: Tuning::Shipped,
        rudder: Rudder::Mss,
        start: Start::OriginNorth,
        switching: Switching::Circle,
        sideslip: Sideslip::Ground,
        current: CurrentSense::Towards,
        steering: Steering::Spline,
        tanker_straight: TankerStraight::Unscaled,
        reward: Reward::Centred,
        time_limit: TimeLimit::Project,
    };

    /// "LOS (thesis)": the project's protocol with every setting the thesis states
    /// (its tuning file and its rudder equation).
    pub const THESIS_SETTINGS: Self = Self {
        tuning: Tuning::Thesis,
        rudder: Rudder::Unlimited,
        ..Self::PROJECT
    };

    /// Every combination of the axes' values, in a fixed order (the last axis varies
    /// fastest; [`Variant::PROJECT`] first).
    #[must_use]
    pub fn all() -> Vec<Self> {
        let mut out = Vec::new();
        for &tuning in Tuning::ALL {
            for &rudder in Rudder::ALL {
                for &start in Start::ALL {
                    for &switching in Switching::ALL {
                        for &sideslip in Sideslip::ALL {
                            for &current in CurrentSense::ALL {
                                for &steering in Steering::ALL {
                                    for &tanker_straight in TankerStraight::ALL {
                                        for &reward in Reward::ALL {
                                            for &time_limit in TimeLimit::ALL {
                                                out.push(Self {
                                                    tuning,
                                                    rudder,
                                                    start,
                                                    switching,
                                                    sideslip,
                                                    current,
                                                    steering,
                                                    tanker_straight,
                                                    reward,
                                                    time_limit,
                                                });
                                            }
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The axes' value names, in the order of [`AXES`].
    #[must_use]
    pub fn values(&self) -> [&'static str; 10] {
        [
            self.tuning.name(),
            self.rudder.name(),
            self.start.name(),
            self.switching.name(),
            self.sideslip.name(),
            self.current.name(),
            self.steering.name(),
            self.tanker_straight.name(),
            self.reward.name(),
            self.time_limit.name(),
        ]
    }

    /// A file-name slug: the value names joined by `_`.
    #[must_use]
    pub fn slug(&self) -> String {
        self.values().join("_")
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = AXES
            .iter()
            .zip(self.values())
            .map(|(a, v)| format!("{a}={v}"))
            .collect();
        write!(f, "{}", parts.join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_combination_once_with_the_project_first() {
        let all = Variant::all();
        let expected = Tuning::ALL.len()
            * Rudder::ALL.len()
            * Start::ALL.len()
            * Switching::ALL.len()
            * Sideslip::ALL.len()
            * CurrentSense::ALL.len()
            * Steering::ALL.len()
            * TankerStraight::ALL.len()
            * Reward::ALL.len()
            * TimeLimit::ALL.len();
        assert_eq!(all.len(), expected);
        assert_eq!(all.len(), 2 * 2 * 2 * 3 * 3 * 2 * 2 * 2 * 3 * 3);
        assert_eq!(all[0], Variant::PROJECT);
        let unique: std::collections::HashSet<_> = all.iter().collect();
        assert_eq!(unique.len(), all.len());
        assert!(all.contains(&Variant::THESIS_SETTINGS));
        assert_eq!(
            Variant::PROJECT.slug(),
            "shipped_mss_origin-north_circle_ground_towards_spline_x1_centred_project"
        );
    }
}
