//! The learner behind `helmsman-rl`'s [`Agent`] trait: acting, exploring, storing
//! transitions and updating, as the trainer loop calls them.

use helmsman_rl::{ActionSource, Agent, RlError, Transition, UpdateStats};

use super::DdpgAgent;
use crate::DdpgError;

impl Agent for DdpgAgent {
    type Error = DdpgError;

    fn act(&mut self, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        DdpgAgent::act(self, obs)
    }

    fn explore(
        &mut self,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), DdpgError> {
        let a = self.actor_norm(obs)?;
        let g = match guide {
            Some(g) if g.len() != self.action_dim() => {
                return Err(RlError::Dimension {
                    what: "guide action",
                    got: g.len(),
                    expected: self.action_dim(),
                }
                .into());
            }
            Some(g) => Some(self.to_norm(g)),
            None => None,
        };
        let (e, src) = self.exploration.apply(&a, g.as_deref())?;
        Ok((self.denorm(&e), src))
    }

    fn begin_episode(&mut self) {
        self.exploration.begin_episode();
    }

    fn observe(&mut self, t: Transition<'_>) -> Result<(), DdpgError> {
        if t.action.len() != self.action_dim() {
            return Err(RlError::Dimension {
                what: "action",
                got: t.action.len(),
                expected: self.action_dim(),
            }
            .into());
        }
        if let Some((index, &value)) = t.action.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(RlError::NonFinite {
                what: "action",
                index,
                value,
            }
            .into());
        }
        let a: Vec<f64> = self
            .to_norm(t.action)
            .into_iter()
            .map(|v| v.clamp(-1.0, 1.0))
            .collect();
        self.replay.push(Transition { action: &a, ..t })?;
        Ok(())
    }

    fn ready(&self) -> bool {
        self.replay.len() >= self.config.batch_size.max(self.config.min_replay)
    }

    fn update(&mut self) -> Result<UpdateStats, DdpgError> {
        if !self.ready() {
            return Err(DdpgError::NotReady {
                have: self.replay.len(),
                need: self.config.batch_size.max(self.config.min_replay),
            });
        }
        let mut batch = std::mem::take(&mut self.batch);
        let r = self
            .replay
            .sample_into(self.config.batch_size, &mut batch)
            .map_err(DdpgError::from)
            .and_then(|()| self.update_on(&batch));
        self.batch = batch;
        r
    }
}
