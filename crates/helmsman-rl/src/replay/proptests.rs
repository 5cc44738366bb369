use super::*;
use proptest::prelude::*;

proptest! {
    /// After any number of pushes the buffer holds exactly the most recent
    /// `min(n, capacity)` transitions, each in slot `i mod capacity`.
    #[test]
    fn holds_the_most_recent_transitions(cap in 1usize..20, n in 0usize..70) {
        let mut b = ReplayBuffer::new(cap, 1, 1, 0).unwrap();
        for i in 0..n {
            let v = i as f64;
            b.push(Transition { obs: &[v], action: &[-v], reward: v, next_obs: &[v + 1.0], terminated: i % 2 == 0, truncated: false, demonstration: false }).unwrap();
        }
        prop_assert_eq!(b.len(), n.min(cap));
        prop_assert_eq!(b.next_slot(), n % cap);
        for i in n.saturating_sub(cap)..n {
            let t = b.get(i % cap).unwrap();
            prop_assert_eq!(t.reward, i as f32);
            prop_assert_eq!(t.obs, &[i as f32][..]);
            prop_assert_eq!(t.terminated, i % 2 == 0);
        }
        if n > 0 {
            let batch = b.sample(64).unwrap();
            prop_assert!(batch.slots.iter().all(|&s| s < b.len()));
        }
    }
}
