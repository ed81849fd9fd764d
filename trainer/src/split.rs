//! The train/validation split, by environment: every record of a held-out environment is in
//! validation, so the validation error measures generalisation to unseen layouts.
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// Example indices of each side of a split.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Split {
    /// Training examples.
    pub train: Vec<usize>,
    /// Validation examples.
    pub val: Vec<usize>,
    /// Held-out environments, sorted.
    pub val_envs: Vec<String>,
    /// Number of training environments.
    pub train_envs: usize,
}

/// Splits examples (given by their environment ids) so that about `fraction` of the
/// environments are held out; the choice depends only on the set of environments and `seed`.
/// With two or more environments and a positive fraction, both sides get at least one; a
/// single environment cannot be held out.
pub fn by_environment(env_ids: &[&str], fraction: f64, seed: u64) -> Split {
    let envs: Vec<&str> = env_ids
        .iter()
        .copied()
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut shuffled = envs.clone();
    shuffled.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let mut held = (fraction * envs.len() as f64).round() as usize;
    if envs.len() < 2 {
        held = 0;
    } else if fraction > 0.0 {
        held = held.clamp(1, envs.len() - 1);
    }
    let val_envs: BTreeSet<&str> = shuffled.into_iter().take(held).collect();
    let (mut train, mut val) = (Vec::new(), Vec::new());
    for (i, e) in env_ids.iter().enumerate() {
        if val_envs.contains(e) {
            val.push(i);
        } else {
            train.push(i);
        }
    }
    Split {
        train,
        val,
        train_envs: envs.len() - val_envs.len(),
        val_envs: val_envs.into_iter().map(String::from).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_environment_is_on_both_sides() {
        let ids: Vec<String> = (0..200).map(|i| format!("env{}", i % 23)).collect();
        let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
        let s = by_environment(&refs, 0.2, 7);
        assert_eq!(s.train.len() + s.val.len(), 200);
        assert_eq!(s.val_envs.len(), 5);
        for &i in &s.train {
            assert!(!s.val_envs.contains(&ids[i]));
        }
        for &i in &s.val {
            assert!(s.val_envs.contains(&ids[i]));
        }
        // The same environments, in another order, give the same held-out set.
        let mut rev = refs.clone();
        rev.reverse();
        assert_eq!(by_environment(&rev, 0.2, 7).val_envs, s.val_envs);
        assert_ne!(by_environment(&refs, 0.2, 8).val_envs, s.val_envs);
    }

    #[test]
    fn small_sets_keep_both_sides() {
        let s = by_environment(&["a", "b"], 0.01, 1);
        assert_eq!((s.train.len(), s.val.len()), (1, 1));
        let s = by_environment(&["a", "a"], 0.5, 1);
        assert_eq!((s.train.len(), s.val.len()), (2, 0));
        let s = by_environment(&["a", "b", "c"], 0.0, 1);
        assert!(s.val.is_empty());
    }
}
