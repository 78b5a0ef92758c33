//! Trace signatures in the grid domain's search: they lose no solution baseline finds.

use tracesynth_engine::{
    run_config, solves, Config, Domain, Equivalence, Limits, MatchMode, Problem,
};
use tracesynth_robotball::{generate_grid, grid_domain, GridGenerator, GridState};

#[test]
fn signatures_solve_every_random_grid_problem_baseline_solves() {
    let params = GridGenerator {
        depths: vec![7, 8],
        per_depth: 15,
        seed: 21,
        ..GridGenerator::default()
    };
    let problems = generate_grid(&params).unwrap().problems;
    let domain = grid_domain();
    let limits = Limits {
        budget: 5_000,
        max_size: 14,
        ..Limits::default()
    };
    let run = |name: &str, p: &Problem<GridState>| {
        run_config(domain, p, &Config::named(name).unwrap(), None, &limits)
    };
    let mut solved = 0;
    for p in &problems {
        let problem = p.problem(MatchMode::Exact);
        let base = run("baseline", &problem).unwrap();
        let sig = run("signatures", &problem).unwrap();
        assert_eq!(sig.equivalence, Equivalence::Trace, "{}", p.id);
        if let Some(found) = &sig.program {
            assert!(
                solves(domain, &problem, found),
                "{}: {}",
                p.id,
                domain.print(found)
            );
        }
        if let Some(found) = &base.program {
            assert!(solves(domain, &problem, found));
            assert!(
                sig.program.is_some(),
                "{}: baseline found {}",
                p.id,
                domain.print(found)
            );
            eprintln!(
                "{} depth {}: baseline {} programs, signatures {}",
                p.id, p.depth, base.enumerated, sig.enumerated
            );
            solved += 1;
        }
    }
    assert!(
        solved >= problems.len() / 3,
        "{solved} of {}",
        problems.len()
    );
}

/// At depth 10 two loops nest, so the budget can bind: the work is tracked, against one limit
/// when the demonstrations' grids have one side or several, and signatures still lose nothing.
#[test]
fn where_the_budget_binds_work_is_tracked_and_signatures_lose_nothing() {
    let domain = grid_domain();
    let limits = Limits {
        budget: 3_000,
        max_depth: 10,
        max_size: 14,
        ..Limits::default()
    };
    let run = |name: &str, p: &Problem<GridState>| {
        run_config(domain, p, &Config::named(name).unwrap(), None, &limits).unwrap()
    };
    for sizes in [(4, 4), (4, 6)] {
        let params = GridGenerator {
            depths: vec![7, 8],
            per_depth: 4,
            sizes,
            seed: 5,
            ..GridGenerator::default()
        };
        let mut solved = 0;
        for p in generate_grid(&params).unwrap().problems {
            let problem = p.problem(MatchMode::Exact);
            let support = domain.trace_support(&problem, limits.max_depth).unwrap();
            assert!(support.work_limit.is_some(), "{}", p.id);
            let base = run("baseline", &problem);
            let sig = run("signatures", &problem);
            assert_eq!(sig.equivalence, Equivalence::Trace, "{}", p.id);
            if let Some(found) = &sig.program {
                assert!(solves(domain, &problem, found), "{}", domain.print(found));
            }
            if base.program.is_some() {
                assert!(sig.program.is_some(), "{sizes:?} {}", p.id);
                solved += 1;
            }
        }
        assert!(solved > 0, "{sizes:?}");
    }
}
