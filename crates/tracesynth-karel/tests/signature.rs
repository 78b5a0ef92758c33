//! Karel's trace signatures against the interpreter, and the signature search against exact
//! enumeration.
//!
//! - Differential: for every node of reference programs and of random programs, under the
//!   three semantics presets, the signature composed from the children's
//!   (`Domain::meaning`, as the bank computes it) equals the one found by running the node's
//!   code with the interpreter from every trace position and following the trace; and its
//!   work says exactly under which budgets such a run finishes.
//! - Search: with trace signatures the search finds a solution exactly when exact
//!   enumeration without equivalence does, of the same (least) cost, and what it finds solves
//!   the problem.

use proptest::prelude::*;
use std::ops::ControlFlow;
use tracesynth_engine::{
    run_config, solves, Config, Contexts, Domain, Equivalence, Example, Limits, MatchMode,
    MeaningRequest, Problem, Step,
};
use tracesynth_grammar::Program;
use tracesynth_karel::{
    execute, random_program, run_in_place, Budget, Counting, KarelDomain, KarelGrammar,
    KarelProgram, Observer, Op, Outcome, Part, RandomWorld, Semantics, World,
};

/// The three presets with their grammars, and PyPI `karel`'s with a call limit of 2,000, so
/// that programs with loops over sequences finish and their counts are checked.
fn domains() -> Vec<KarelDomain> {
    let domain = |grammar: &str, semantics: Semantics| KarelDomain {
        grammar: KarelGrammar::by_name(grammar).unwrap(),
        semantics,
    };
    vec![
        domain("thesis", Semantics::thesis()),
        domain("karel", Semantics::karel()),
        domain("karel-for-synthesis", Semantics::karel_for_synthesis()),
        domain("karel", with_limit(&Semantics::karel(), 2_000)),
    ]
}

/// Examples of `reference` on seeded random worlds where it finishes (at most 4).
fn problem(domain: &KarelDomain, reference: &KarelProgram, seed: u64) -> Option<Problem<World>> {
    let params = RandomWorld {
        rows: 4,
        cols: 4,
        ..RandomWorld::default()
    };
    let examples: Vec<Example<World>> = (0..6)
        .filter_map(|i| {
            let input = World::random(&params, seed * 16 + i).unwrap().with_bag(3);
            let run = execute(reference, &input, &domain.semantics, true);
            (run.outcome == Outcome::Finished).then(|| run.into_example(input))
        })
        .take(4)
        .collect();
    (!examples.is_empty()).then(|| Problem::new(examples, MatchMode::Exact))
}

/// Every node of `tree`, children before parents, with its part and composed signature.
struct Signed {
    part: Part,
    signature: Option<Vec<Step>>,
}

fn sign(
    domain: &KarelDomain,
    tree: &Program,
    code: &mut Vec<Op>,
    contexts: &Contexts<'_, World>,
    out: &mut Vec<Signed>,
) -> Option<usize> {
    let kids = tree
        .children
        .iter()
        .map(|c| sign(domain, c, code, contexts, out))
        .collect::<Option<Vec<usize>>>()?;
    let parts: Vec<Part> = kids.iter().map(|&k| out[k].part).collect();
    let part = domain.compose(code, tree.rule, &parts)?;
    let children: Vec<Option<&[Step]>> =
        kids.iter().map(|&k| out[k].signature.as_deref()).collect();
    let all: Vec<u32> = (0..contexts.len() as u32).collect();
    let mut steps = vec![Step::default(); all.len()];
    let ask = MeaningRequest {
        arena: code,
        rule: tree.rule,
        part,
        children: &children,
        contexts,
        at: &all,
        track_work: true,
    };
    let signed = domain.meaning(&ask, &mut steps);
    out.push(Signed {
        part,
        signature: signed.then_some(steps),
    });
    Some(out.len() - 1)
}

/// Follows the trace from context `at` while each change is the trace's next state.
struct Follow<'a, 'p> {
    contexts: &'a Contexts<'p, World>,
    at: u32,
    last: u32,
    on_trace: bool,
}

impl Observer for Follow<'_, '_> {
    fn changed(&mut self, world: &World) -> ControlFlow<()> {
        if self.on_trace && self.at < self.last && self.contexts.state(self.at + 1) == world {
            self.at += 1;
        } else {
            self.on_trace = false;
        }
        ControlFlow::Continue(())
    }
}

/// Runs `code` from context `at` as a program under `semantics`: where it returns along the
/// trace, or `None` when it departs, runs past the end, or does not finish.
fn run_from(
    code: &[Op],
    at: u32,
    contexts: &Contexts<'_, World>,
    semantics: &Semantics,
) -> Option<u32> {
    let last = contexts
        .bounds()
        .iter()
        .find(|(first, last)| (*first..=*last).contains(&at))
        .unwrap()
        .1;
    let mut world = contexts.state(at).clone();
    let mut follow = Follow {
        contexts,
        at,
        last,
        on_trace: true,
    };
    let stats = run_in_place(code, &mut world, semantics, &mut follow);
    (stats.outcome == Outcome::Finished && follow.on_trace).then_some(follow.at)
}

/// `semantics` with its budget's limit set to `max`.
fn with_limit(semantics: &Semantics, max: u64) -> Semantics {
    let counting = semantics.budget.map_or(Counting::Events, |b| b.counting);
    Semantics {
        budget: Some(Budget { counting, max }),
        ..semantics.clone()
    }
}

/// Checks every node's signature against runs; returns how many (node, context) pairs it
/// checked that return on the trace.
fn check_tree(domain: &KarelDomain, tree: &Program, problem: &Problem<World>) -> usize {
    let contexts = Contexts::new(problem).unwrap();
    let (mut code, mut nodes) = (Vec::new(), Vec::new());
    sign(domain, tree, &mut code, &contexts, &mut nodes);
    let generous = with_limit(&domain.semantics, 1_000_000);
    let mut returning = 0;
    for node in &nodes {
        let Some(signature) = &node.signature else {
            continue;
        };
        let ops = match node.part {
            Part::Code { .. } => node.part.code(&code).to_vec(),
            Part::Action(a) => vec![Op::Act(a)],
            Part::Cond(c) => {
                for (p, step) in signature.iter().enumerate() {
                    assert_eq!(*step, Step::test(c.holds(contexts.state(p as u32))));
                }
                continue;
            }
            Part::Count(_) => panic!("a REPEAT count has no signature"),
        };
        for (p, step) in signature.iter().enumerate() {
            let ran = run_from(&ops, p as u32, &contexts, &generous);
            let composed = (!step.is_failed()).then_some(step.position());
            assert_eq!(composed, ran, "{ops:?} from context {p}: {step:?}");
            if step.is_failed() {
                continue;
            }
            returning += 1;
            // The work says under which budgets the run finishes.
            let need = u64::from(step.work.need);
            for max in [
                0,
                need.saturating_sub(2),
                need.saturating_sub(1),
                need,
                need + 1,
            ] {
                let limited = with_limit(&domain.semantics, max);
                let finished = run_from(&ops, p as u32, &contexts, &limited).is_some();
                assert_eq!(
                    finished,
                    step.work.fits(max),
                    "{ops:?} from context {p} with limit {max}: {step:?}"
                );
            }
        }
    }
    returning
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    /// Composed signatures are what the interpreter does, on the nodes of the reference
    /// program (which follow its traces) and of random programs (which mostly do not).
    #[test]
    fn signatures_are_what_runs_do(seed in 0u64..1_000_000, which in 0usize..4) {
        let domain = &domains()[which];
        let grammar = &domain.grammar;
        let reference = random_program(grammar, 7, seed).unwrap();
        let Some(problem) = problem(domain, &reference, seed) else {
            return Ok(());
        };
        let mut returning = check_tree(domain, &grammar.to_tree(&reference).unwrap(), &problem);
        for k in 1..4 {
            let other = random_program(grammar, 7, seed ^ (k << 40)).unwrap();
            returning += check_tree(domain, &grammar.to_tree(&other).unwrap(), &problem);
        }
        prop_assert!(returning > 0, "the reference's own nodes return on its traces");
    }
}

/// The signature search solves what exact enumeration solves, at the same least cost.
#[test]
fn signatures_solve_what_exact_enumeration_solves_at_the_same_cost() {
    let limits = Limits {
        budget: 300_000,
        max_depth: 6,
        max_size: 9,
        ..Limits::default()
    };
    let (mut both, mut compared) = (0, 0);
    for domain in &domains()[..3] {
        for seed in 0..12 {
            let reference = random_program(&domain.grammar, 5, 7_000 + seed).unwrap();
            let Some(problem) = problem(domain, &reference, seed) else {
                continue;
            };
            let exact = Config::named("baseline").unwrap();
            let traced = Config::named("signatures").unwrap();
            let e = run_config(domain, &problem, &exact, None, &limits).unwrap();
            let t = run_config(domain, &problem, &traced, None, &limits).unwrap();
            assert_eq!(t.equivalence, Equivalence::Trace);
            if let Some(program) = &t.program {
                assert!(solves(domain, &problem, program), "{seed}: {t:?}");
            }
            if e.program.is_some() {
                both += 1;
                assert!(
                    t.program.is_some(),
                    "{}: {reference} {t:?}",
                    domain.semantics.name
                );
                assert_eq!(t.cost, e.cost, "{}: {reference}", domain.semantics.name);
                assert!(t.enumerated <= e.enumerated.max(1) * 2, "{t:?} {e:?}");
            } else if e.stop.name() == "SpaceExhausted" {
                assert!(t.program.is_none(), "no solution in the space: {t:?}");
            }
            compared += 1;
        }
    }
    assert!(
        both >= 12,
        "{both} of {compared} problems solved by exact enumeration"
    );
}

/// Where signatures are not sound the search says it fell back to observational equivalence.
#[test]
fn signatures_fall_back_where_they_are_not_sound() {
    let domain = &domains()[0];
    let reference = random_program(&domain.grammar, 5, 3).unwrap();
    let problem = problem(domain, &reference, 3).unwrap();
    let limits = Limits {
        budget: 2_000,
        ..Limits::default()
    };
    let run = |config: &Config, problem: &Problem<World>| {
        run_config(domain, problem, config, None, &limits).unwrap()
    };
    let traced = Config::named("signatures").unwrap();
    assert_eq!(run(&traced, &problem).equivalence, Equivalence::Trace);
    let output_only = Problem::new(problem.examples.clone(), MatchMode::Output);
    assert_eq!(
        run(&traced, &output_only).equivalence,
        Equivalence::Observational
    );
    let mut beam = Config::thesis("baseline").unwrap();
    beam.equivalence = Equivalence::Trace;
    assert_eq!(run(&beam, &problem).equivalence, Equivalence::Observational);
    let io_fit = Config::named("probe+signatures").unwrap();
    assert_eq!(
        run(&io_fit, &problem).equivalence,
        Equivalence::Observational
    );
    let mut broken = problem.clone();
    broken.examples[0].trace.pop();
    broken.examples[0]
        .trace
        .push(World::from_ascii("###\n#>#\n###\n").unwrap());
    assert_eq!(
        run(&traced, &broken).equivalence,
        Equivalence::Observational
    );
}

/// The time limit stops a signature search with the limit as its reason, in words too.
#[test]
fn the_time_limit_stops_a_signature_search_with_its_reason() {
    let domain = &domains()[0];
    let reference = tracesynth_karel::parse(
        "REPEAT(R=4, (putMarker; (move; (turnLeft; (move; pickMarker)))))",
        &domain.grammar,
    )
    .unwrap();
    let problem = problem(domain, &reference, 5).unwrap();
    let limits = Limits {
        budget: 10_000_000,
        max_depth: 12,
        max_size: 60,
        time_limit: Some(std::time::Duration::ZERO),
    };
    let signatures = Config::named("signatures").unwrap();
    let r = run_config(domain, &problem, &signatures, None, &limits).unwrap();
    assert_eq!(
        r.stop,
        tracesynth_engine::StopReason::TimeLimit(std::time::Duration::ZERO)
    );
    assert_eq!(r.stop.to_string(), "the time limit of 0.000 s passed");
}
