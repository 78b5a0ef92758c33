//! From continuous trajectories to symbolic traces on the grid: the robot's cell, the ball's
//! cell and whether the robot holds the ball.
//!
//! A body's cell changes only once the body is at least [`Abstraction::margin`] (a share of
//! the cell side) inside the new cell, on each axis separately. That is hysteresis: a body
//! that jitters on a cell border, or grazes a corner, keeps the cell it had, so noise makes no
//! spurious states. A held ball is on the robot's cell, as the grid semantics says; a ball
//! that is let go starts from the robot's cell.
//!
//! ```
//! use tracesynth_robotball_continuous::abstraction::Abstraction;
//! let mut a = Abstraction::new(4, 1.0, [0.5, 0.5], [0.5, 0.5]);
//! assert_eq!(a.update([1.05, 0.5], [0.5, 0.5], false).robot, (0, 0), "just over the border");
//! assert_eq!(a.update([1.3, 0.5], [0.5, 0.5], false).robot, (1, 0), "well inside");
//! assert_eq!(a.update([0.95, 0.5], [0.5, 0.5], false).robot, (1, 0), "back over, not far");
//! ```

use tracesynth_robotball::GridState;

/// One instant of a trajectory: the robot's position, the ball's, and whether it is held.
pub type Point = ([f32; 2], [f32; 2], bool);

/// The share of a cell's side a body must be inside a new cell before it counts as there.
pub const DEFAULT_MARGIN: f32 = 0.2;

/// The running abstraction of one trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Abstraction {
    /// The grid's side.
    pub size: u8,
    /// A cell's side.
    pub cell: f32,
    /// The share of a cell's side a body must be inside a new cell ([`DEFAULT_MARGIN`]).
    pub margin: f32,
    state: GridState,
}

impl Abstraction {
    /// The abstraction of a trajectory that starts with the robot and the ball at these
    /// positions, the ball not held; each starts on the cell that contains it.
    pub fn new(size: u8, cell: f32, robot: [f32; 2], ball: [f32; 2]) -> Abstraction {
        let containing = |p: [f32; 2]| (index(p[0], cell, size), index(p[1], cell, size));
        Abstraction {
            size,
            cell,
            margin: DEFAULT_MARGIN,
            state: GridState {
                robot: containing(robot),
                ball: containing(ball),
                holds: false,
                size,
            },
        }
    }

    /// The grid state after the bodies moved to these positions.
    pub fn update(&mut self, robot: [f32; 2], ball: [f32; 2], holding: bool) -> GridState {
        let s = &mut self.state;
        s.robot = (
            hysteresis(s.robot.0, robot[0], self.cell, self.margin, self.size),
            hysteresis(s.robot.1, robot[1], self.cell, self.margin, self.size),
        );
        s.ball = if holding || s.holds {
            s.robot
        } else {
            (
                hysteresis(s.ball.0, ball[0], self.cell, self.margin, self.size),
                hysteresis(s.ball.1, ball[1], self.cell, self.margin, self.size),
            )
        };
        s.holds = holding;
        *s
    }

    /// The current grid state.
    pub fn state(&self) -> GridState {
        self.state
    }
}

fn index(p: f32, cell: f32, size: u8) -> u8 {
    (p / cell).floor().clamp(0.0, f32::from(size) - 1.0) as u8
}

/// `current`, or the cell that contains `p` when `p` is at least `margin` cells inside it.
fn hysteresis(current: u8, p: f32, cell: f32, margin: f32, size: u8) -> u8 {
    let k = index(p, cell, size);
    if k == current {
        return k;
    }
    let inside = p / cell - f32::from(k);
    let lo_ok = k == 0 || inside >= margin;
    let hi_ok = k == size - 1 || 1.0 - inside >= margin;
    if lo_ok && hi_ok {
        k
    } else {
        current
    }
}

/// The symbolic trace of a trajectory of `(robot position, ball position, holding)`
/// samples under hysteresis of `margin` ([`Abstraction::margin`]): the first sample's state
/// and every state that differs from the one before it.
pub fn trace(size: u8, cell: f32, margin: f32, samples: &[Point]) -> Vec<GridState> {
    let Some(&(robot, ball, holding)) = samples.first() else {
        return Vec::new();
    };
    let mut a = Abstraction::new(size, cell, robot, ball);
    a.margin = margin;
    let mut out = vec![a.update(robot, ball, holding)];
    for &(robot, ball, holding) in &samples[1..] {
        let s = a.update(robot, ball, holding);
        if Some(&s) != out.last() {
            out.push(s);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A clean trajectory: the robot walks cell centre to cell centre along `path`, in
    /// `per_cell` samples a cell, grabbing at `grab` and dropping at `drop` (path indices).
    fn walk(path: &[(u8, u8)], per_cell: usize, grab: usize, drop: usize) -> Vec<Point> {
        let centre = |c: (u8, u8)| [f32::from(c.0) + 0.5, f32::from(c.1) + 0.5];
        let mut ball = centre(path[grab]);
        let mut out = vec![(centre(path[0]), ball, false)];
        for (i, pair) in path.windows(2).enumerate() {
            let (a, b) = (centre(pair[0]), centre(pair[1]));
            let holding = i >= grab && i < drop;
            if i == grab {
                out.push((a, ball, true));
            }
            for k in 1..=per_cell {
                let t = k as f32 / per_cell as f32;
                let r = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                if holding {
                    ball = r;
                }
                out.push((r, ball, holding));
            }
            if i + 1 == drop {
                out.push((b, ball, false));
            }
        }
        out
    }

    fn path(moves: &[u8], size: u8) -> Vec<(u8, u8)> {
        let mut p = vec![(0u8, 0u8)];
        for &m in moves {
            let (x, y) = *p.last().unwrap();
            let next = match m % 4 {
                0 if x + 1 < size => (x + 1, y),
                1 if y + 1 < size => (x, y + 1),
                2 if x > 0 => (x - 1, y),
                3 if y > 0 => (x, y - 1),
                _ => continue,
            };
            p.push(next);
        }
        p
    }

    #[test]
    fn a_clean_walk_gives_one_state_per_cell_and_grip_change() {
        let p = [(0, 0), (1, 0), (2, 0), (2, 1)];
        let t = trace(4, 1.0, DEFAULT_MARGIN, &walk(&p, 10, 1, 3));
        let robots: Vec<_> = t.iter().map(|s| s.robot).collect();
        assert_eq!(robots, [(0, 0), (1, 0), (1, 0), (2, 0), (2, 1), (2, 1)]);
        let holds: Vec<_> = t.iter().map(|s| s.holds).collect();
        assert_eq!(holds, [false, false, true, true, true, false]);
        assert_eq!(t.last().unwrap().ball, (2, 1));
        assert_eq!(t[1].ball, (1, 0), "the ball lay on the second cell");
    }

    #[test]
    fn a_body_on_a_border_keeps_its_cell_and_walls_clamp() {
        let mut a = Abstraction::new(3, 1.0, [0.5, 0.5], [2.5, 2.5]);
        for x in [0.9, 1.1, 0.95, 1.15, 1.05] {
            assert_eq!(a.update([x, 0.5], [2.5, 2.5], false).robot, (0, 0), "{x}");
        }
        assert_eq!(a.update([2.99, 2.99], [2.5, 2.5], false).robot, (2, 2));
        assert_eq!(
            a.update([3.4, -0.2], [2.5, 2.5], false).robot,
            (2, 0),
            "clamped"
        );
    }

    proptest! {
        /// Noise smaller than the margin on every sample of a walk gives the clean walk's trace.
        #[test]
        fn noisy_trajectories_give_the_clean_trace(
            moves in proptest::collection::vec(0u8..4, 1..12),
            seed in any::<u64>(),
            amplitude in 0.0f32..0.19,
        ) {
            let p = path(&moves, 5);
            prop_assume!(p.len() >= 2);
            let clean = walk(&p, 8, 0, p.len() - 1);
            let mut x = seed | 1;
            let mut noise = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                ((x >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * amplitude
            };
            let noisy: Vec<_> = clean
                .iter()
                .map(|&(r, b, h)| ([r[0] + noise(), r[1] + noise()], [b[0] + noise(), b[1] + noise()], h))
                .collect();
            prop_assert_eq!(trace(5, 1.0, DEFAULT_MARGIN, &noisy), trace(5, 1.0, DEFAULT_MARGIN, &clean));
        }
    }
}
