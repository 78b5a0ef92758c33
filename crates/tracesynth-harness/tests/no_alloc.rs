//! A vector env's step allocates nothing: the checked actions and the reset seeds go to
//! buffers the batch keeps, so only the domain's own `act` could allocate.
//!
//! A counting global allocator wraps the system one ([`CountingAllocator`]) and counts the
//! test thread's allocations.

use tracesynth_harness::fixtures::CountingAllocator;
use tracesynth_harness::{EnvCore, Step, VecEnv};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator::new();

/// Counts its actions up; the episode ends at 7, so batches keep resetting.
#[derive(Clone)]
struct Tally(u32);

impl EnvCore for Tally {
    type Obs = f32;
    type RawAction = f32;
    type Action = [f32; 2];
    type Reward = f32;
    type Error = String;
    const ACTION_WIDTH: usize = 2;
    const PARALLEL_FROM: usize = usize::MAX;

    fn parse_action(raw: &[f32]) -> Result<[f32; 2], String> {
        Ok([raw[0], raw[1]])
    }
    fn invalid(message: String) -> String {
        message
    }
    fn observation_len(&self) -> usize {
        1
    }
    fn begin(&mut self, seed: u64) {
        self.0 = (seed % 3) as u32;
    }
    fn observe(&self, out: &mut [f32]) {
        out[0] = self.0 as f32;
    }
    fn act(&mut self, action: [f32; 2], obs: &mut [f32]) -> Step<f32> {
        self.0 += (action[0] + action[1]) as u32;
        self.observe(obs);
        Step {
            reward: 1.0,
            terminated: self.0 >= 7,
            truncated: false,
        }
    }
}

#[test]
fn steps_and_resets_allocate_nothing() {
    let n = 64;
    let mut envs = VecEnv::from_envs(vec![Tally(0); n]);
    let (mut obs, actions) = (vec![0.0; n], vec![1.0; 2 * n]);
    let (mut rewards, mut terminated, mut truncated) =
        (vec![0.0; n], vec![false; n], vec![false; n]);
    envs.reset(&vec![None; n], &mut obs).unwrap();
    let before = GLOBAL.allocations();
    for k in 0..1000 {
        envs.step(
            &actions,
            &mut obs,
            &mut rewards,
            &mut terminated,
            &mut truncated,
        )
        .unwrap();
        if k % 10 == 0 {
            envs.reset_ended(&mut obs);
        }
    }
    assert_eq!(GLOBAL.allocations(), before);
}
