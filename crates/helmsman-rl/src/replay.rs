//! Uniform experience replay with preallocated `f32` storage.

use std::io::{Read, Write};

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::RlError;
use crate::rng::{RngState, seeded_rng};

/// One transition `(x, u, r, x′)` with its end-of-episode flags, borrowed from the caller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<'a> {
    /// Observation `x` before the action.
    pub obs: &'a [f64],
    /// Action `u` applied (in whatever units the owner of the buffer chooses).
    pub action: &'a [f64],
    /// Reward `r`.
    pub reward: f64,
    /// Observation `x′` after the action.
    pub next_obs: &'a [f64],
    /// The episode truly ended at `x′` (no bootstrapping from `x′`).
    pub terminated: bool,
    /// The episode was cut off at `x′` by a time limit (bootstrapping from `x′` is correct).
    pub truncated: bool,
    /// The action came from a guide (e.g. LOS during guided training: the blended action
    /// of eq. 3.21, the guide's own with ω = 1) rather than from the learner's policy and
    /// noise; learners may treat such rows apart (DDPGfD).
    pub demonstration: bool,
}

/// A transition as stored (`f32`), see [`ReplayBuffer::get`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StoredTransition<'a> {
    /// Observation.
    pub obs: &'a [f32],
    /// Action.
    pub action: &'a [f32],
    /// Reward.
    pub reward: f32,
    /// Next observation.
    pub next_obs: &'a [f32],
    /// Terminated flag.
    pub terminated: bool,
    /// Truncated flag.
    pub truncated: bool,
    /// Demonstration flag.
    pub demonstration: bool,
}

/// A sampled minibatch, row-major: row `i` of `obs` is `obs[i*obs_dim..(i+1)*obs_dim]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Batch {
    /// Number of rows.
    pub size: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Observations, `size × obs_dim`.
    pub obs: Vec<f32>,
    /// Actions, `size × action_dim`.
    pub actions: Vec<f32>,
    /// Rewards, `size`.
    pub rewards: Vec<f32>,
    /// Next observations, `size × obs_dim`.
    pub next_obs: Vec<f32>,
    /// 1.0 where the transition terminated, else 0.0.
    pub terminated: Vec<f32>,
    /// 1.0 where the transition was truncated, else 0.0 (informational; targets bootstrap).
    pub truncated: Vec<f32>,
    /// 1.0 where the action was a demonstration, else 0.0 (empty when not recorded).
    pub demonstration: Vec<f32>,
    /// Buffer slots the rows were drawn from.
    pub slots: Vec<usize>,
}

/// Fixed-capacity ring buffer of transitions, sampled uniformly with replacement.
///
/// Storage is allocated once in [`ReplayBuffer::new`] (`f32`, one flat array per field).
/// When full, the oldest transition is overwritten. [`ReplayBuffer::sample`] draws every
/// stored slot `0..len` with equal probability from the buffer's own seeded generator, so
/// a run is reproducible and the sampler state can be checkpointed ([`ReplayBuffer::write_to`]).
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    capacity: usize,
    obs_dim: usize,
    action_dim: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_obs: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    demonstration: Vec<bool>,
    len: usize,
    next: usize,
    pushed: u64,
    rng: ChaCha8Rng,
}

/// Salt used to derive the replay sampler's seed from the user seed.
const REPLAY_SALT: u64 = 0x5245_504c_4159;
const MAGIC: &[u8; 8] = b"HMRPLY01";

fn finite_f32(what: &'static str, values: &[f64], out: &mut [f32]) -> Result<(), RlError> {
    for (index, (&v, o)) in values.iter().zip(out.iter_mut()).enumerate() {
        let x = v as f32;
        if !x.is_finite() {
            return Err(RlError::NonFinite {
                what,
                index,
                value: v,
            });
        }
        *o = x;
    }
    Ok(())
}

/// `n` default values, allocated fallibly: [`RlError::OutOfMemory`] naming `what` when
/// the allocator refuses (an address-space limit makes `vec!` abort the process instead).
fn zeroed<T: Clone + Default>(what: &'static str, n: usize) -> Result<Vec<T>, RlError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| RlError::OutOfMemory {
        what,
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    })?;
    v.resize(n, T::default());
    Ok(v)
}

impl ReplayBuffer {
    /// Allocates a buffer for `capacity` transitions of the given widths; `seed` seeds the sampler.
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] if `capacity`, `obs_dim` or `action_dim` is zero or the
    /// storage size overflows; [`RlError::OutOfMemory`] if the allocator refuses the storage.
    pub fn new(
        capacity: usize,
        obs_dim: usize,
        action_dim: usize,
        seed: u64,
    ) -> Result<Self, RlError> {
        for (field, v) in [
            ("replay buffer capacity", capacity),
            ("replay buffer obs_dim", obs_dim),
            ("replay buffer action_dim", action_dim),
        ] {
            if v == 0 {
                return Err(RlError::OutOfRange {
                    field,
                    value: 0.0,
                    allowed: ">= 1",
                });
            }
        }
        let n_obs = capacity.checked_mul(obs_dim).ok_or(RlError::Invalid {
            field: "replay buffer capacity",
            reason: "capacity times obs_dim overflows usize",
        })?;
        let n_act = capacity.checked_mul(action_dim).ok_or(RlError::Invalid {
            field: "replay buffer capacity",
            reason: "capacity times action_dim overflows usize",
        })?;
        Ok(Self {
            capacity,
            obs_dim,
            action_dim,
            obs: zeroed("replay buffer observations", n_obs)?,
            actions: zeroed("replay buffer actions", n_act)?,
            rewards: zeroed("replay buffer rewards", capacity)?,
            next_obs: zeroed("replay buffer next observations", n_obs)?,
            terminated: zeroed("replay buffer flags", capacity)?,
            truncated: zeroed("replay buffer flags", capacity)?,
            demonstration: zeroed("replay buffer flags", capacity)?,
            len: 0,
            next: 0,
            pushed: 0,
            rng: seeded_rng(seed, REPLAY_SALT),
        })
    }

    /// Maximum number of stored transitions.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Number of stored transitions.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether nothing is stored yet.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Observation width.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action width.
    #[must_use]
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }
    /// Transitions pushed since creation (including overwritten ones).
    #[must_use]
    pub fn total_pushed(&self) -> u64 {
        self.pushed
    }
    /// The slot the next push writes to.
    #[must_use]
    pub fn next_slot(&self) -> usize {
        self.next
    }

    /// Stores a transition, overwriting the oldest one when full.
    ///
    /// # Errors
    /// [`RlError::Dimension`] for wrong widths, [`RlError::NonFinite`] for a NaN or infinite
    /// value (or one that overflows `f32`); the buffer is unchanged on error.
    pub fn push(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        check_dim("observation", t.obs.len(), self.obs_dim)?;
        check_dim("action", t.action.len(), self.action_dim)?;
        check_dim("next observation", t.next_obs.len(), self.obs_dim)?;
        let reward = t.reward as f32;
        if !reward.is_finite() {
            return Err(RlError::NonFinite {
                what: "reward",
                index: 0,
                value: t.reward,
            });
        }
        // Validate everything into scratch first so that a bad value leaves the slot intact.
        let mut o = vec![0.0f32; self.obs_dim];
        let mut a = vec![0.0f32; self.action_dim];
        let mut n = vec![0.0f32; self.obs_dim];
        finite_f32("observation", t.obs, &mut o)?;
        finite_f32("action", t.action, &mut a)?;
        finite_f32("next observation", t.next_obs, &mut n)?;
        let s = self.next;
        self.obs[s * self.obs_dim..(s + 1) * self.obs_dim].copy_from_slice(&o);
        self.actions[s * self.action_dim..(s + 1) * self.action_dim].copy_from_slice(&a);
        self.next_obs[s * self.obs_dim..(s + 1) * self.obs_dim].copy_from_slice(&n);
        self.rewards[s] = reward;
        self.terminated[s] = t.terminated;
        self.truncated[s] = t.truncated;
        self.demonstration[s] = t.demonstration;
        self.next = (s + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        self.pushed += 1;
        Ok(())
    }

    /// The stored transition in `slot`, if that slot holds one.
    #[must_use]
    pub fn get(&self, slot: usize) -> Option<StoredTransition<'_>> {
        (slot < self.len).then(|| {
            let (od, ad) = (self.obs_dim, self.action_dim);
            StoredTransition {
                obs: &self.obs[slot * od..(slot + 1) * od],
                action: &self.actions[slot * ad..(slot + 1) * ad],
                reward: self.rewards[slot],
                next_obs: &self.next_obs[slot * od..(slot + 1) * od],
                terminated: self.terminated[slot],
                truncated: self.truncated[slot],
                demonstration: self.demonstration[slot],
            }
        })
    }

    /// Draws `batch_size` slots uniformly (with replacement) from `0..len`.
    ///
    /// # Errors
    /// [`RlError::EmptyBuffer`] if nothing is stored, [`RlError::OutOfRange`] or [`RlError::Invalid`] for a zero batch size.
    pub fn sample(&mut self, batch_size: usize) -> Result<Batch, RlError> {
        let mut batch = Batch::default();
        self.sample_into(batch_size, &mut batch)?;
        Ok(batch)
    }

    /// Like [`ReplayBuffer::sample`] but reuses `batch`'s allocations.
    ///
    /// # Errors
    /// As [`ReplayBuffer::sample`].
    pub fn sample_into(&mut self, batch_size: usize, batch: &mut Batch) -> Result<(), RlError> {
        if self.len == 0 {
            return Err(RlError::EmptyBuffer);
        }
        if batch_size == 0 {
            return Err(RlError::OutOfRange {
                field: "batch size",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        let (od, ad) = (self.obs_dim, self.action_dim);
        batch.size = batch_size;
        batch.obs_dim = od;
        batch.action_dim = ad;
        for v in [
            &mut batch.obs,
            &mut batch.actions,
            &mut batch.rewards,
            &mut batch.next_obs,
        ] {
            v.clear();
        }
        batch.terminated.clear();
        batch.truncated.clear();
        batch.demonstration.clear();
        batch.slots.clear();
        for _ in 0..batch_size {
            let s = self.rng.random_range(0..self.len);
            batch.slots.push(s);
            batch.obs.extend_from_slice(&self.obs[s * od..(s + 1) * od]);
            batch
                .actions
                .extend_from_slice(&self.actions[s * ad..(s + 1) * ad]);
            batch.rewards.push(self.rewards[s]);
            batch
                .next_obs
                .extend_from_slice(&self.next_obs[s * od..(s + 1) * od]);
            batch
                .terminated
                .push(if self.terminated[s] { 1.0 } else { 0.0 });
            batch
                .truncated
                .push(if self.truncated[s] { 1.0 } else { 0.0 });
            batch
                .demonstration
                .push(if self.demonstration[s] { 1.0 } else { 0.0 });
        }
        Ok(())
    }

    /// State of the sampling generator.
    #[must_use]
    pub fn rng_state(&self) -> RngState {
        RngState::of(&self.rng)
    }

    /// Writes the whole buffer (contents, ring position, sampler state) in a versioned
    /// little-endian binary format with a trailing FNV-1a checksum.
    ///
    /// # Errors
    /// [`RlError::Io`] if writing fails.
    pub fn write_to<W: Write>(&self, w: W) -> Result<(), RlError> {
        let mut w = HashWriter::new(w);
        w.put(MAGIC)?;
        for v in [
            self.capacity as u64,
            self.obs_dim as u64,
            self.action_dim as u64,
            self.len as u64,
            self.next as u64,
            self.pushed,
        ] {
            w.put(&v.to_le_bytes())?;
        }
        let rng: String = self.rng_state().into();
        w.put(&(rng.len() as u64).to_le_bytes())?;
        w.put(rng.as_bytes())?;
        let (od, ad, n) = (self.obs_dim, self.action_dim, self.len);
        put_f32(&mut w, &self.obs[..n * od])?;
        put_f32(&mut w, &self.actions[..n * ad])?;
        put_f32(&mut w, &self.rewards[..n])?;
        put_f32(&mut w, &self.next_obs[..n * od])?;
        let flags: Vec<u8> = (0..n)
            .map(|i| {
                u8::from(self.terminated[i])
                    | (u8::from(self.truncated[i]) << 1)
                    | (u8::from(self.demonstration[i]) << 2)
            })
            .collect();
        w.put(&flags)?;
        let sum = w.hash;
        w.inner.write_all(&sum.to_le_bytes()).map_err(io)?;
        w.inner.flush().map_err(io)
    }

    /// Reads a buffer written by [`ReplayBuffer::write_to`].
    ///
    /// # Errors
    /// [`RlError::Format`] naming the problem (bad magic, checksum mismatch, truncated or
    /// unreadable data), [`RlError::ReplayHeader`] for an inconsistent header,
    /// [`RlError::ReplayFlag`] for an undefined flag byte, [`RlError::RngState`] for a
    /// malformed sampler state.
    pub fn read_from<R: Read>(r: R) -> Result<Self, RlError> {
        let mut r = HashReader {
            inner: r,
            hash: FNV_OFFSET,
        };
        let mut magic = [0u8; 8];
        r.take(&mut magic)?;
        if &magic != MAGIC {
            return Err(format_err(
                "bad magic (not a replay buffer file or wrong version)",
            ));
        }
        let mut h = [0u64; 6];
        for v in &mut h {
            *v = r.u64()?;
        }
        let [capacity, obs_dim, action_dim, len, next, pushed] = h;
        let to_usize =
            |v: u64| usize::try_from(v).map_err(|_| format_err("header value too large"));
        let (capacity, obs_dim, action_dim, len, next) = (
            to_usize(capacity)?,
            to_usize(obs_dim)?,
            to_usize(action_dim)?,
            to_usize(len)?,
            to_usize(next)?,
        );
        if len > capacity || next >= capacity.max(1) || (len < capacity && next != len) {
            return Err(RlError::ReplayHeader {
                capacity,
                len,
                next,
            });
        }
        let rng_len = to_usize(r.u64()?)?;
        if rng_len > 1024 {
            return Err(format_err("RNG state too long"));
        }
        let mut rng_bytes = vec![0u8; rng_len];
        r.take(&mut rng_bytes)?;
        let rng_text =
            String::from_utf8(rng_bytes).map_err(|_| format_err("RNG state not UTF-8"))?;
        let rng = RngState::try_from(rng_text)?.to_rng();
        let mut buf = Self::new(capacity, obs_dim, action_dim, 0)?;
        r.f32s(&mut buf.obs[..len * obs_dim])?;
        r.f32s(&mut buf.actions[..len * action_dim])?;
        r.f32s(&mut buf.rewards[..len])?;
        r.f32s(&mut buf.next_obs[..len * obs_dim])?;
        let mut flags = zeroed("replay buffer flags", len)?;
        r.take(&mut flags)?;
        for (i, f) in flags.iter().enumerate() {
            if *f > 7 {
                return Err(RlError::ReplayFlag { slot: i, byte: *f });
            }
            buf.terminated[i] = f & 1 != 0;
            buf.truncated[i] = f & 2 != 0;
            buf.demonstration[i] = f & 4 != 0;
        }
        let expected = r.hash;
        let mut sum = [0u8; 8];
        r.inner
            .read_exact(&mut sum)
            .map_err(|_| format_err("file truncated (no checksum)"))?;
        if u64::from_le_bytes(sum) != expected {
            return Err(format_err("checksum mismatch (file corrupt)"));
        }
        buf.len = len;
        buf.next = next;
        buf.pushed = pushed;
        buf.rng = rng;
        Ok(buf)
    }
}

fn check_dim(what: &'static str, got: usize, expected: usize) -> Result<(), RlError> {
    if got == expected {
        Ok(())
    } else {
        Err(RlError::Dimension {
            what,
            got,
            expected,
        })
    }
}

fn io(source: std::io::Error) -> RlError {
    RlError::Io { source }
}

fn format_err(reason: &'static str) -> RlError {
    RlError::Format {
        what: "replay buffer",
        reason,
    }
}

/// FNV-1a 64-bit offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Folds `bytes` into an FNV-1a 64-bit hash.
#[must_use]
pub fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

struct HashWriter<W> {
    inner: W,
    hash: u64,
}
impl<W: Write> HashWriter<W> {
    fn new(inner: W) -> Self {
        Self {
            inner,
            hash: FNV_OFFSET,
        }
    }
    fn put(&mut self, b: &[u8]) -> Result<(), RlError> {
        self.hash = fnv1a(self.hash, b);
        self.inner.write_all(b).map_err(io)
    }
}
fn put_f32<W: Write>(w: &mut HashWriter<W>, v: &[f32]) -> Result<(), RlError> {
    let mut bytes = Vec::with_capacity(v.len() * 4);
    for x in v {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    w.put(&bytes)
}

struct HashReader<R> {
    inner: R,
    hash: u64,
}
impl<R: Read> HashReader<R> {
    fn take(&mut self, b: &mut [u8]) -> Result<(), RlError> {
        self.inner
            .read_exact(b)
            .map_err(|_| format_err("file truncated"))?;
        self.hash = fnv1a(self.hash, b);
        Ok(())
    }
    fn u64(&mut self) -> Result<u64, RlError> {
        let mut b = [0u8; 8];
        self.take(&mut b)?;
        Ok(u64::from_le_bytes(b))
    }
    fn f32s(&mut self, out: &mut [f32]) -> Result<(), RlError> {
        let mut bytes = vec![0u8; out.len() * 4];
        self.take(&mut bytes)?;
        for (o, c) in out.iter_mut().zip(bytes.chunks_exact(4)) {
            *o = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod proptests;
