//! The grid domain's trace signatures ([`tracesynth_engine::signature`]): what a sequence,
//! operation, primitive or condition does from every position of the demonstrated traces,
//! composed from its children's without running the interpreter.
//!
//! Only a primitive is applied to a trace state ([`Primitive::apply`], the interpreter's own
//! rule): one that changes nothing returns where it started, one that changes the state
//! advances along the trace or fails off it ([`Contexts::advance`]). A sequence follows its
//! first part's step with its rest's, an `IF` takes its branch's, a `WHILE` iterates its body's
//! for at most [`WHILE_CAP_PER_SIDE`](crate::WHILE_CAP_PER_SIDE)` * n` iterations per execution, as the interpreter has
//! it. Unlike Karel's silent stop, a grid `WHILE` whose condition still holds after its cap
//! fails the run: so a body that returns where it started (it changed nothing) repeats that
//! iteration to the cap, where the condition still holds, and the loop fails.
//!
//! The run's budget is counted as work ([`crate::work_units`]), checked before each primitive
//! runs as the interpreter checks it.

use crate::work_units::{unit, while_cap, work_limit};
use crate::{Condition, GridDomain, GridState, Kind, Primitive};
use tracesynth_engine::{fill, Contexts, MeaningRequest, Step, Work};

impl GridDomain {
    /// See [`tracesynth_engine::Domain::meaning`].
    pub(crate) fn meaning_of(&self, ask: &MeaningRequest<'_, '_, Self>, out: &mut [Step]) -> bool {
        let &MeaningRequest {
            rule,
            children,
            contexts,
            at,
            track_work,
            ..
        } = ask;
        let kid = |i: usize| children.get(i).copied().flatten();
        match self.kind(rule) {
            Kind::Pass => {
                let Some(child) = kid(0) else { return false };
                fill(out, at, |p| child[p as usize]);
            }
            Kind::Prim(prim) => {
                // The limit of `support`, from the same examples' sides.
                let inputs = contexts.bounds().iter().map(|b| contexts.state(b.0).size);
                let limit = if track_work { work_limit(inputs) } else { None };
                fill(out, at, |p| {
                    let step = act(prim, p, contexts);
                    match limit {
                        Some(m) => {
                            let u = unit(m, contexts.state(p).size);
                            let u = u.try_into().expect("a unit is at most the limit");
                            step.spend(Work::CHECK_BELOW.then(Work::count(u)))
                        }
                        None => step,
                    }
                });
            }
            Kind::Cond(c) => fill(out, at, |p| test(c, contexts.state(p))),
            Kind::Seq => {
                let (Some(first), Some(rest)) = (kid(0), kid(1)) else {
                    return false;
                };
                fill(out, at, |p| {
                    let s = first[p as usize];
                    if s.is_failed() {
                        s
                    } else {
                        s.then(rest[s.position() as usize])
                    }
                });
            }
            Kind::If => {
                let (Some(cond), Some(then), Some(other)) = (kid(0), kid(1), kid(2)) else {
                    return false;
                };
                fill(out, at, |p| {
                    let branch = if cond[p as usize].holds() {
                        then
                    } else {
                        other
                    };
                    branch[p as usize]
                });
            }
            Kind::While => {
                let (Some(cond), Some(body)) = (kid(0), kid(1)) else {
                    return false;
                };
                fill(out, at, |p| {
                    iterate(p, cond, body, while_cap(contexts.state(p).size))
                });
            }
        }
        true
    }
}

/// What primitive `prim` does from context `p` (without its work).
fn act(prim: Primitive, p: u32, contexts: &Contexts<'_, GridState>) -> Step {
    let state = contexts.state(p);
    let next = prim.apply(*state);
    if next == *state {
        Step::at(p)
    } else {
        contexts.advance(p, &next)
    }
}

/// A condition's step in `state`.
fn test(c: Condition, state: &GridState) -> Step {
    Step::test(c.holds(state))
}

/// A `WHILE` loop's step from context `p`: while the condition holds and fewer than `cap`
/// iterations ran, its body; after `cap` iterations the run fails if the condition still
/// holds. A body that returns where it started repeats the same iteration to the cap, with the
/// condition still holding there, so the loop fails.
fn iterate(p: u32, cond: &[Step], body: &[Step], cap: u64) -> Step {
    let mut s = Step::at(p);
    let mut iterations = 0u64;
    loop {
        let here = s.position();
        let holds = cond[here as usize].holds();
        if !holds {
            return s;
        }
        if iterations >= cap {
            return Step::failed(here);
        }
        let b = body[here as usize];
        s = s.then(b);
        iterations += 1;
        if s.is_failed() {
            return s;
        }
        if b.position() == here {
            return Step::failed(here);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::work_units::budget;
    use crate::{execute, Arena, Run};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use tracesynth_engine::{Domain, Example, MatchMode, Problem};
    use tracesynth_grammar::Program;

    fn random_state(rng: &mut ChaCha8Rng, size: u8) -> GridState {
        let cell = |rng: &mut ChaCha8Rng| (rng.random_range(0..size), rng.random_range(0..size));
        let robot = cell(rng);
        let holds = rng.random_bool(0.2);
        let ball = if holds || rng.random_bool(0.3) {
            robot
        } else {
            cell(rng)
        };
        GridState {
            robot,
            ball,
            holds,
            size,
        }
    }

    /// A problem of the traces of random reference programs on random states, and the
    /// references.
    fn problem(rng: &mut ChaCha8Rng, sizes: (u8, u8)) -> (Problem<GridState>, Vec<Program>) {
        let d = GridDomain::new();
        let mut examples = Vec::new();
        let mut references = Vec::new();
        for _ in 0..rng.random_range(1..4) {
            let p = d.grammar().random_program(rng, 9).unwrap();
            let size = rng.random_range(sizes.0..=sizes.1);
            let start = random_state(rng, size);
            let trace = execute(&d, &p, &start).trace;
            examples.push(Example {
                input: start,
                output: *trace.last().unwrap(),
                trace,
            });
            references.push(p);
        }
        (Problem::new(examples, MatchMode::Exact), references)
    }

    /// A tree compiled bottom-up with each node's signature from every context, computed by
    /// [`Domain::meaning`] from its children's, as the bank does.
    struct Signed {
        part: u32,
        signature: Vec<Step>,
        subtrees: Vec<(u32, Vec<Step>, Program)>,
    }

    fn sign(
        d: &GridDomain,
        arena: &mut Arena,
        tree: &Program,
        contexts: &Contexts<'_, GridState>,
        track: bool,
    ) -> Signed {
        let mut subtrees = Vec::new();
        let mut parts = Vec::new();
        let mut sigs = Vec::new();
        for c in &tree.children {
            let s = sign(d, arena, c, contexts, track);
            parts.push(s.part);
            sigs.push(s.signature);
            subtrees.extend(s.subtrees);
        }
        let part = d.compose(arena, tree.rule, &parts).unwrap();
        let all: Vec<u32> = (0..contexts.len() as u32).collect();
        let kids: Vec<Option<&[Step]>> = sigs.iter().map(|s| Some(&s[..])).collect();
        let mut out = vec![Step::default(); all.len()];
        let ask = MeaningRequest {
            arena,
            rule: tree.rule,
            part,
            children: &kids,
            contexts,
            at: &all,
            track_work: track,
        };
        assert!(d.meaning(&ask, &mut out));
        subtrees.push((part, out.clone(), tree.clone()));
        Signed {
            part,
            signature: out,
            subtrees,
        }
    }

    /// The reference: runs `part` with the interpreter from context `p`'s state with `budget`
    /// primitives, following the trace while each change is its next state. Whether it
    /// returned on the trace, where, and the primitives it ran.
    fn reference(
        d: &GridDomain,
        arena: &Arena,
        part: u32,
        contexts: &Contexts<'_, GridState>,
        p: u32,
        budget: usize,
    ) -> (bool, u32, u64) {
        let last = contexts
            .bounds()
            .iter()
            .find(|b| (b.0..=b.1).contains(&p))
            .unwrap()
            .1;
        let mut at = p;
        let mut on = true;
        let mut follow = |s: &GridState| {
            if on && at < last && contexts.state(at + 1) == s {
                at += 1;
            } else {
                on = false;
            }
        };
        let mut run = Run {
            state: *contexts.state(p),
            budget,
            step: &mut follow,
        };
        let finished = d.exec(arena, part, &mut run);
        let used = (budget - run.budget) as u64;
        (finished && on, at, used)
    }

    /// What [`check`] saw: steps that returned on the trace after a change, and tracked steps
    /// on the trace that the budget makes fail.
    #[derive(Default)]
    struct Seen {
        moved: usize,
        over_budget: usize,
        /// Steps that counted work in units of a mixed-side limit.
        scaled: usize,
    }

    fn check(
        problem: &Problem<GridState>,
        trees: &[Program],
        seen: &mut Seen,
    ) -> Result<(), TestCaseError> {
        let d = GridDomain::new();
        let contexts = Contexts::new(problem).unwrap();
        for tree in trees {
            for track in [false, true] {
                let mut arena = Arena::default();
                let signed = sign(&d, &mut arena, tree, &contexts, track);
                for (part, sig, sub) in &signed.subtrees {
                    if matches!(d.kind(sub.rule), Kind::Cond(_)) {
                        for (p, s) in sig.iter().enumerate() {
                            let c = match d.kind(sub.rule) {
                                Kind::Cond(c) => c,
                                _ => unreachable!(),
                            };
                            prop_assert_eq!(s.holds(), c.holds(contexts.state(p as u32)));
                        }
                        continue;
                    }
                    for (p, &s) in sig.iter().enumerate() {
                        let p = p as u32;
                        let text = d.print(sub);
                        if !track {
                            prop_assert_eq!(s.work, Work::NONE);
                            let (ok, at, _) =
                                reference(&d, &arena, *part, &contexts, p, usize::MAX);
                            prop_assert_eq!(!s.is_failed(), ok, "{} from {}", text, p);
                            if ok {
                                prop_assert_eq!(s.position(), at, "{} from {}", text, p);
                            }
                            continue;
                        }
                        // Work is counted in units of the common limit `m`.
                        let sizes = problem.examples.iter().map(|e| e.input.size);
                        let m = work_limit(sizes).unwrap();
                        let n = budget(contexts.state(p).size);
                        let unit = unit(m, contexts.state(p).size);
                        // As the bank has it: a step whose work exceeds the limit fails.
                        let fits = !s.is_failed() && s.work.fits(m);
                        let (ok, at, used) = reference(&d, &arena, *part, &contexts, p, n as usize);
                        prop_assert_eq!(fits, ok, "{} from {}: {:?}", text, p, s);
                        seen.moved += usize::from(ok && at != p);
                        seen.over_budget += usize::from(!s.is_failed() && !fits);
                        seen.scaled += usize::from(unit > 1 && s.work.done > 0);
                        if !s.is_failed() {
                            // Without a budget the run returns where the step says.
                            let (free, end, spent) =
                                reference(&d, &arena, *part, &contexts, p, usize::MAX);
                            prop_assert!(free, "{} from {}", text, p);
                            prop_assert_eq!(s.position(), end, "{} from {}", text, p);
                            prop_assert_eq!(spent * unit, u64::from(s.work.done));
                            if ok {
                                prop_assert_eq!((at, used), (end, spent));
                            }
                            // The work says exactly which budgets the run fits in: a budget
                            // of `b` primitives is `b * unit` units.
                            let w = s.work;
                            let least = u64::from(w.need.saturating_sub(1)).div_ceil(unit);
                            for b in [least.saturating_sub(1), least, least + 1, 0] {
                                let (ok, at, used) =
                                    reference(&d, &arena, *part, &contexts, p, b as usize);
                                prop_assert_eq!(
                                    ok,
                                    w.fits(b * unit),
                                    "{} from {} with {}",
                                    text,
                                    p,
                                    b
                                );
                                if ok {
                                    prop_assert_eq!((at, used), (end, spent));
                                }
                            }
                        } else {
                            let (ok, _, _) = reference(&d, &arena, *part, &contexts, p, usize::MAX);
                            prop_assert!(!ok, "{} from {} fails with any budget", text, p);
                        }
                    }
                }
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Composed signatures of random programs and their subprograms say what the
        /// interpreter does along the traces of random reference programs from every context:
        /// where it returns or that it fails, and with work tracked, exactly which budgets it
        /// fits and how many primitives it runs.
        #[test]
        fn signatures_compose_as_the_interpreter_runs(seed in any::<u64>()) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let small = rng.random_bool(0.5);
            let (problem, references) = problem(&mut rng, if small { (2, 3) } else { (3, 6) });
            let d = GridDomain::new();
            let mut trees = references;
            for _ in 0..4 {
                trees.push(d.grammar().random_program(&mut rng, 8).unwrap());
            }
            check(&problem, &trees, &mut Seen::default())?;
        }
    }

    /// The property is not vacuous: on small grids many subprograms follow the traces, and
    /// some are kept from them by the budget alone.
    #[test]
    fn the_differential_check_sees_moves_and_budgets() {
        let d = GridDomain::new();
        let mut seen = Seen::default();
        for seed in 0..150 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (mut problem, mut trees) = problem(&mut rng, (2, 3));
            // A run that follows its trace but spends its budget of 36 (about 48 moves).
            let pace = "WHILE(notAtRight, (WHILE(notAtBottom, moveDown); WHILE(notAtTop, moveUp)))";
            let pace = d.parse_tree(pace).unwrap();
            let start = random_state(&mut rng, 3);
            let run = execute(&d, &pace, &start);
            problem.examples.push(Example {
                input: start,
                output: *run.trace.last().unwrap(),
                trace: run.trace,
            });
            trees.push(pace);
            // On a 2x2 grid (budget 16): 15 or 16 no-ops, then the one move of the trace.
            let corner = GridState {
                robot: (0, 0),
                ball: (1, 1),
                holds: false,
                size: 2,
            };
            let right = Primitive::MoveRight.apply(corner);
            problem.examples.push(Example {
                input: corner,
                output: right,
                trace: vec![corner, right],
            });
            for n in [15, 16] {
                let text = format!("({}moveRight)", "moveUp; ".repeat(n));
                trees.push(d.parse_tree(&text).unwrap());
            }
            check(&problem, &trees, &mut seen).unwrap();
        }
        assert!(seen.moved > 100, "{}", seen.moved);
        assert!(seen.over_budget > 0);
        assert!(seen.scaled > 0);
    }

    #[test]
    fn a_stalled_while_fails_and_a_capped_one_ends_where_its_condition_fails() {
        let d = GridDomain::new();
        let start = GridState {
            robot: (0, 1),
            ball: (2, 2),
            holds: false,
            size: 4,
        };
        let walk = d.parse_tree("WHILE(notAtRight, moveRight)").unwrap();
        let trace = execute(&d, &walk, &start).trace;
        let problem = Problem::new(
            vec![Example {
                input: start,
                output: *trace.last().unwrap(),
                trace,
            }],
            MatchMode::Exact,
        );
        let contexts = Contexts::new(&problem).unwrap();
        let sig = |text: &str, track: bool| {
            let tree = d.parse_tree(text).unwrap();
            sign(&d, &mut Arena::default(), &tree, &contexts, track).signature
        };
        assert_eq!(sig("WHILE(notAtRight, moveRight)", false)[0], Step::at(3));
        assert_eq!(
            sig("WHILE(notAtRight, moveRight)", true)[0].work,
            Work { done: 3, need: 4 }
        );
        assert!(sig("WHILE(notAtRight, grab)", false)[0].is_failed());
        assert_eq!(sig("WHILE(atRight, grab)", false)[0], Step::at(0));
        assert_eq!(sig("WHILE(atRight, grab)", false)[3], Step::failed(3));
        assert!(sig("moveDown", false)[0].is_failed(), "off the trace");
        assert_eq!(sig("moveLeft", false)[0], Step::at(0), "a no-op stays");
        assert_eq!(
            sig("moveRight", false)[3],
            Step::at(3),
            "at the wall: a no-op"
        );
        assert!(
            sig("moveDown", false)[3].is_failed(),
            "past the trace's end"
        );
    }
}
