//! The stand-in prior for the HYSYNTH rows when no LLM samples are given.

use crate::dataset::BenchmarkProblem;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tracesynth_engine::RuleCounts;
use tracesynth_grammar::{Grammar, Program};

/// The stand-in prior: random edits of the reference program as prior samples.
///
/// It is **not an LLM**. It stands in for an LLM that has seen the examples, by sampling
/// programs near the answer: each sample is the problem's reference program with every node
/// replaced, with probability `rate`, by a random subtree of the same nonterminal (one rule
/// drawn uniformly at each node, within the thesis' max depth). The rules of the samples are
/// counted per node depth, as HYSYNTH counts an LLM's answers. Lower rates leak more of the
/// answer, so a result with this prior says how much help it had, and every row and report
/// names it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandInPrior {
    /// Samples per problem (HYSYNTH drew 100 from its LLM).
    pub samples: usize,
    /// The probability that a node is replaced by a random subtree.
    pub rate: f64,
    /// The seed; each problem's samples also depend on its id.
    pub seed: u64,
}

/// The height edited samples stay within: the thesis' max depth 8.
const MAX_HEIGHT: usize = 9;

impl StandInPrior {
    /// How rows and reports name it.
    pub fn label(&self) -> String {
        format!(
            "stand-in prior (not an LLM): {} random edits of the reference at rate {}, seed {}",
            self.samples, self.rate, self.seed
        )
    }

    /// The samples for `problem`, deterministic for the seed and the problem's id.
    pub fn samples(&self, problem: &BenchmarkProblem) -> Vec<Program> {
        let grammar = problem.grammar.grammar();
        let reference = problem
            .grammar
            .to_tree(&problem.program)
            .expect("a dataset's reference program is in its grammar");
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ fnv(&problem.id));
        (0..self.samples)
            .map(|_| edit(grammar, &reference, self.rate, 0, &mut rng))
            .collect()
    }

    /// The samples' rule counts per node depth.
    pub fn counts(&self, problem: &BenchmarkProblem) -> RuleCounts {
        let mut counts = RuleCounts::new(problem.grammar.grammar().len());
        for sample in self.samples(problem) {
            counts.add_program(&sample);
        }
        counts
    }
}

/// `tree` with each node replaced by a random subtree with probability `rate`.
fn edit(
    grammar: &Grammar,
    tree: &Program,
    rate: f64,
    depth: usize,
    rng: &mut ChaCha8Rng,
) -> Program {
    if rng.random::<f64>() < rate {
        let lhs = grammar.rule(tree.rule).lhs;
        if let Some(random) = grammar.random_program_at(rng, lhs, MAX_HEIGHT.saturating_sub(depth))
        {
            return random;
        }
    }
    let children = tree
        .children
        .iter()
        .map(|c| edit(grammar, c, rate, depth + 1, rng))
        .collect();
    Program::new(tree.rule, children)
}

/// FNV-1a of a problem id, so that each problem draws its own samples.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dataset;

    #[test]
    fn rate_zero_counts_the_reference_and_edits_are_seeded() {
        let data = Dataset::standard();
        let problem = &data.problems[60];
        let exact = StandInPrior {
            samples: 7,
            rate: 0.0,
            seed: 3,
        };
        let tree = problem.grammar.to_tree(&problem.program).unwrap();
        let counts = exact.counts(problem);
        for (rule, depth) in tree.nodes_with_depth() {
            let uses = tree
                .nodes_with_depth()
                .filter(|&(r, d)| (r, d) == (rule, depth))
                .count();
            assert_eq!(counts.rows()[depth][rule.0 as usize], 7.0 * uses as f64);
        }
        let total: f64 = counts.rows().iter().flatten().sum();
        assert_eq!(total, 7.0 * tree.size() as f64);
        let noisy = StandInPrior { rate: 0.3, ..exact };
        let a = noisy.samples(problem);
        assert_eq!(a, noisy.samples(problem), "seeded");
        assert_ne!(a, noisy.samples(&data.problems[61]), "per problem");
        assert!(a.iter().any(|s| *s != tree), "edits happen at rate 0.3");
        for s in &a {
            problem.grammar.grammar().check(s).unwrap();
            assert!(s.height() <= MAX_HEIGHT);
        }
        assert!(noisy.label().contains("not an LLM"));
    }
}
