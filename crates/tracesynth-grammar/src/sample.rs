//! Exactly uniform sampling of programs by depth and size, by counting.
//!
//! [`Grammar::random_program`] picks a rule uniformly at each node, which favours small
//! programs: most of its draws are far shallower than their depth bound. A benchmark at a
//! target depth needs every program of that depth equally likely. [`ProgramCounts`] counts,
//! for every nonterminal, depth bound and size, how many programs there are, and samples
//! top-down with those counts, so that each program of exactly the asked depth (and at most
//! the size bound) is drawn with the same probability. Depth is counted as the
//! [crate docs](crate#depth) define it: a leaf has depth 1.
//!
//! Counts are `f64`: exact up to 2^53 and approximate (by relative 2^-53) beyond, which
//! changes the sampling probabilities by as little.

use crate::{Grammar, NonterminalId, Program, RuleId};
use rand::{Rng, RngExt};

/// The seed of attempt `k` at `depth` of a generator seeded with `seed`: SplitMix64 over the
/// three, so nearby attempts get unrelated streams and each attempt can be drawn on its own
/// (in parallel, in any order).
pub fn stream_seed(seed: u64, depth: usize, k: u64) -> u64 {
    let mut z = seed ^ (depth as u64).rotate_left(48) ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Checks that a generator's parameter `name` is from `lo` to `hi`; the error names it.
pub fn check_range(name: &str, value: usize, lo: usize, hi: usize) -> Result<(), String> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!("{name} must be from {lo} to {hi}, got {value}"))
    }
}

/// Checks a generator's target depths: at least one, distinct, each from 1 to `max_size`
/// (a program has at least as many nodes as levels).
pub fn check_depths(depths: &[usize], max_size: usize) -> Result<(), String> {
    if depths.is_empty() {
        return Err("give at least one depth".into());
    }
    for (i, &depth) in depths.iter().enumerate() {
        check_range(&format!("depths[{i}]"), depth, 1, max_size)?;
        if depths[..i].contains(&depth) {
            return Err(format!("depth {depth} is given twice"));
        }
    }
    Ok(())
}

/// How many programs each nonterminal has, by [depth](crate#depth) bound and size, and exactly
/// uniform sampling by depth from those counts: every program of exactly the asked depth (and
/// at most the size bound) is drawn with the same probability, unlike
/// [`Grammar::random_program`], which favours small programs. Counts are `f64`, exact up to
/// 2^53 and off by a relative 2^-53 beyond, which changes the probabilities as little.
///
/// ```
/// use rand::SeedableRng;
/// use tracesynth_grammar::{Grammar, ProgramCounts};
/// // E = x | f(E) | g(E, E)
/// let mut b = Grammar::builder("toy", "E");
/// let e = b.nonterminal("E");
/// b.rule("x", e, &[]);
/// b.rule("f", e, &[e]);
/// b.rule("g", e, &[e, e]);
/// let g = b.build().unwrap();
/// let counts = ProgramCounts::new(&g, 3, 7);
/// // Depth exactly 2: f(x), g(x, x).
/// assert_eq!(counts.exact(e, 2), 2.0);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let p = counts.sample(&mut rng, e, 3).unwrap();
/// assert_eq!(p.depth(), 3);
/// ```
#[derive(Clone, Debug)]
pub struct ProgramCounts<'g> {
    grammar: &'g Grammar,
    max_depth: usize,
    max_size: usize,
    /// `within[d][nt][s]`: programs rooted at `nt` of depth at most `d` and exactly `s` nodes.
    within: Vec<Vec<Vec<f64>>>,
}

impl<'g> ProgramCounts<'g> {
    /// Counts the programs of `grammar` up to depth `max_depth` and `max_size` nodes.
    pub fn new(grammar: &'g Grammar, max_depth: usize, max_size: usize) -> ProgramCounts<'g> {
        let nts = grammar.nonterminals().len();
        let mut counts = ProgramCounts {
            grammar,
            max_depth,
            max_size,
            within: vec![vec![vec![0.0; max_size + 1]; nts]],
        };
        for h in 1..=max_depth {
            let level = (0..nts)
                .map(|nt| {
                    let mut by_size = vec![0.0; max_size + 1];
                    for &rule in grammar.rules_for(NonterminalId(nt as u16)) {
                        let below = counts.children_within(rule, h - 1);
                        for s in 1..=max_size {
                            by_size[s] += below[s - 1];
                        }
                    }
                    by_size
                })
                .collect();
            counts.within.push(level);
        }
        counts
    }

    /// The number of programs rooted at `lhs` of depth exactly `depth` and at most the size
    /// bound.
    pub fn exact(&self, lhs: NonterminalId, depth: usize) -> f64 {
        (1..=self.max_size)
            .map(|s| self.exact_sized(lhs, depth, s))
            .sum()
    }

    /// Draws uniformly among the programs rooted at `lhs` of depth exactly `depth` and at
    /// most the size bound; `None` when there are none (or `depth` is past the counted
    /// bound).
    pub fn sample<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        lhs: NonterminalId,
        depth: usize,
    ) -> Option<Program> {
        if depth == 0 || depth > self.max_depth {
            return None;
        }
        let sizes: Vec<f64> = (0..=self.max_size)
            .map(|s| self.exact_sized(lhs, depth, s))
            .collect();
        let size = pick(rng, &sizes)?;
        Some(self.draw(rng, lhs, depth, size, true))
    }

    fn at(&self, h: usize, nt: NonterminalId, s: usize) -> f64 {
        self.within[h][nt.0 as usize][s]
    }

    fn exact_sized(&self, nt: NonterminalId, h: usize, s: usize) -> f64 {
        if h == 0 || s == 0 {
            return 0.0;
        }
        self.at(h, nt, s) - self.at(h - 1, nt, s)
    }

    /// By total size: the ways to fill `rule`'s children with programs of depth at most `h`.
    fn children_within(&self, rule: RuleId, h: usize) -> Vec<f64> {
        let dists: Vec<Vec<f64>> = self
            .grammar
            .rule(rule)
            .children
            .iter()
            .map(|&c| self.within[h][c.0 as usize].clone())
            .collect();
        convolve(&dists, self.max_size)
    }

    /// The size distribution of each child of `rule` when child `first` is the first of depth
    /// exactly `h - 1` (those before it are shallower, those after at most as deep).
    fn exact_children(&self, rule: RuleId, h: usize, first: usize) -> Vec<Vec<f64>> {
        let children = &self.grammar.rule(rule).children;
        children
            .iter()
            .enumerate()
            .map(|(j, &c)| {
                (0..=self.max_size)
                    .map(|s| match j.cmp(&first) {
                        std::cmp::Ordering::Less if h >= 2 => self.at(h - 2, c, s),
                        std::cmp::Ordering::Less => 0.0,
                        std::cmp::Ordering::Equal => self.exact_sized(c, h - 1, s),
                        std::cmp::Ordering::Greater => self.at(h - 1, c, s),
                    })
                    .collect()
            })
            .collect()
    }

    /// A uniform program rooted at `lhs` of exactly `size` nodes and depth exactly `h` (when
    /// `exact`) or at most `h`; the counts say one exists.
    fn draw<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        lhs: NonterminalId,
        h: usize,
        size: usize,
        exact: bool,
    ) -> Program {
        // Every (rule, first child of depth exactly h - 1, child size distributions) option,
        // with its number of programs.
        let mut options: Vec<(RuleId, Option<usize>, Vec<Vec<f64>>)> = Vec::new();
        let mut weights = Vec::new();
        for &rule in self.grammar.rules_for(lhs) {
            let children = &self.grammar.rule(rule).children;
            if children.is_empty() {
                let fits = size == 1 && (!exact || h == 1);
                options.push((rule, None, Vec::new()));
                weights.push(if fits { 1.0 } else { 0.0 });
            } else if exact {
                for first in 0..children.len() {
                    let dists = self.exact_children(rule, h, first);
                    weights.push(convolve(&dists, self.max_size)[size - 1]);
                    options.push((rule, Some(first), dists));
                }
            } else {
                let dists: Vec<Vec<f64>> = children
                    .iter()
                    .map(|&c| self.within[h - 1][c.0 as usize].clone())
                    .collect();
                weights.push(convolve(&dists, self.max_size)[size - 1]);
                options.push((rule, None, dists));
            }
        }
        let chosen = pick(rng, &weights).expect("the counts promise a program");
        let (rule, first, dists) = &options[chosen];
        let sizes = split(rng, dists, size - 1, self.max_size);
        let children = &self.grammar.rule(*rule).children;
        let kids = children
            .iter()
            .zip(&sizes)
            .enumerate()
            .map(|(j, (&c, &s))| match first {
                Some(i) if j < *i => self.draw(rng, c, h - 2, s, false),
                Some(i) if j == *i => self.draw(rng, c, h - 1, s, true),
                _ => self.draw(rng, c, h - 1, s, false),
            })
            .collect();
        Program::new(*rule, kids)
    }
}

/// The distribution of the sum of independent sizes, one per distribution, up to `max`.
fn convolve(dists: &[Vec<f64>], max: usize) -> Vec<f64> {
    let mut total = vec![0.0; max + 1];
    total[0] = 1.0;
    for d in dists {
        let mut next = vec![0.0; max + 1];
        for (t, &ways) in total.iter().enumerate().filter(|(_, w)| **w > 0.0) {
            for (a, &w) in d.iter().enumerate().take(max + 1 - t) {
                next[t + a] += ways * w;
            }
        }
        total = next;
    }
    total
}

/// Sizes, one per distribution, summing to `total`, drawn in proportion to their ways.
fn split<R: Rng + ?Sized>(rng: &mut R, dists: &[Vec<f64>], total: usize, max: usize) -> Vec<usize> {
    let mut sizes = Vec::with_capacity(dists.len());
    let mut left = total;
    for (j, d) in dists.iter().enumerate() {
        let rest = convolve(&dists[j + 1..], max);
        let weights: Vec<f64> = (0..=left)
            .map(|a| d.get(a).copied().unwrap_or(0.0) * rest[left - a])
            .collect();
        let a = pick(rng, &weights).expect("the counts promise a split");
        sizes.push(a);
        left -= a;
    }
    sizes
}

/// An index drawn in proportion to `weights`; `None` when they sum to zero.
fn pick<R: Rng + ?Sized>(rng: &mut R, weights: &[f64]) -> Option<usize> {
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return None;
    }
    let mut x = rng.random::<f64>() * total;
    for (i, &w) in weights.iter().enumerate() {
        if x < w {
            return Some(i);
        }
        x -= w;
    }
    weights.iter().rposition(|&w| w > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use std::collections::HashMap;

    /// S = a | b | n(S) | p(S, T); T = c | m(T, S): two nonterminals, arities 0-2.
    fn grammar() -> Grammar {
        let mut b = Grammar::builder("toy", "S");
        let s = b.nonterminal("S");
        let t = b.nonterminal("T");
        b.rule("a", s, &[]);
        b.rule("b", s, &[]);
        b.rule("n", s, &[s]);
        b.rule("p", s, &[s, t]);
        b.rule("c", t, &[]);
        b.rule("m", t, &[t, s]);
        b.build().unwrap()
    }

    /// Every program rooted at `nt` of depth at most `h`, by brute force.
    fn all(g: &Grammar, nt: NonterminalId, h: usize) -> Vec<Program> {
        if h == 0 {
            return Vec::new();
        }
        let mut out = Vec::new();
        for &rule in g.rules_for(nt) {
            let mut partial = vec![Vec::new()];
            for &child in &g.rule(rule).children {
                let options = all(g, child, h - 1);
                partial = partial
                    .iter()
                    .flat_map(|prefix: &Vec<Program>| {
                        options.iter().map(move |o| {
                            let mut p = prefix.clone();
                            p.push(o.clone());
                            p
                        })
                    })
                    .collect();
            }
            out.extend(partial.into_iter().map(|c| Program::new(rule, c)));
        }
        out
    }

    #[test]
    fn counts_match_brute_force() {
        let g = grammar();
        for (h, size) in [(1, 5), (2, 4), (3, 6), (4, 9), (4, 30)] {
            let counts = ProgramCounts::new(&g, h, size);
            for nt in [NonterminalId(0), NonterminalId(1)] {
                let exact = all(&g, nt, h)
                    .iter()
                    .filter(|p| p.depth() == h && p.size() <= size)
                    .count();
                assert_eq!(
                    counts.exact(nt, h),
                    exact as f64,
                    "h {h}, size {size}, {nt:?}"
                );
            }
        }
    }

    #[test]
    fn samples_are_uniform_over_programs_of_the_depth() {
        let g = grammar();
        let (h, size) = (4, 7);
        let counts = ProgramCounts::new(&g, h, size);
        let population: Vec<Program> = all(&g, g.start(), h)
            .into_iter()
            .filter(|p| p.depth() == h && p.size() <= size)
            .collect();
        let n = 60 * population.len();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut seen: HashMap<Program, usize> = HashMap::new();
        for _ in 0..n {
            let p = counts.sample(&mut rng, g.start(), h).unwrap();
            g.check(&p).unwrap();
            *seen.entry(p).or_default() += 1;
        }
        assert!(
            seen.keys().all(|p| population.contains(p)),
            "drew outside the population"
        );
        assert_eq!(seen.len(), population.len(), "every program is drawn");
        // Pearson's chi-square against uniform: far below the 0.1% critical value.
        let expected = n as f64 / population.len() as f64;
        let chi2: f64 = population
            .iter()
            .map(|p| (seen.get(p).copied().unwrap_or(0) as f64 - expected).powi(2) / expected)
            .sum();
        let dof = population.len() as f64 - 1.0;
        let critical = dof + 3.1 * (2.0 * dof).sqrt() + 10.0;
        assert!(
            chi2 < critical,
            "chi2 {chi2} over {critical} with {} programs",
            population.len()
        );
    }

    #[test]
    fn nothing_to_sample_is_none() {
        let g = grammar();
        let counts = ProgramCounts::new(&g, 3, 2);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        assert!(
            counts.sample(&mut rng, g.start(), 3).is_none(),
            "depth 3 needs 3 nodes"
        );
        assert!(
            counts.sample(&mut rng, g.start(), 4).is_none(),
            "past the counted depth"
        );
        assert!(counts.sample(&mut rng, g.start(), 0).is_none());
    }
}
