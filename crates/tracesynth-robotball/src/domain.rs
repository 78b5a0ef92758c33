//! The grid DSL as a [`Domain`] of the synthesis engine: the engine composes programs from
//! the rules ([`crate::rules`]), runs them with the interpreter ([`crate::interpreter`]) and
//! asks the trace signatures ([`crate::signature`]) what they do on the demonstrations.

use crate::interpreter::Run;
use crate::rules::{Arena, Kind, Node};
use crate::{GridDomain, GridState, PRIMITIVES_PER_CELL};
use tracesynth_engine::{Domain, MeaningRequest, Problem, Step, TraceSupport};
use tracesynth_grammar::{Grammar, NonterminalId, RuleId};

impl Domain for GridDomain {
    type State = GridState;
    type Part = u32;
    type Arena = Arena;

    fn grammar(&self) -> &Grammar {
        &self.grammar
    }

    fn compose(&self, arena: &mut Arena, rule: RuleId, children: &[u32]) -> Option<u32> {
        let mut kids = [0; 3];
        kids[..children.len()].copy_from_slice(children);
        arena.nodes.push(Node { rule, kids });
        Some(arena.nodes.len() as u32 - 1)
    }

    fn run(
        &self,
        arena: &Arena,
        program: u32,
        input: &GridState,
        step: &mut dyn FnMut(&GridState),
    ) -> bool {
        let cells = usize::from(input.size) * usize::from(input.size);
        let mut run = Run {
            state: *input,
            budget: PRIMITIVES_PER_CELL * cells,
            step,
        };
        self.exec(arena, program, &mut run)
    }

    /// Sequences, operations and primitives run; conditions do not.
    fn runs(&self, nt: NonterminalId) -> bool {
        !self
            .grammar
            .rules_for(nt)
            .iter()
            .all(|&r| matches!(self.kind(r), Kind::Cond(_)))
    }

    fn prints_as_child(&self, rule: RuleId) -> bool {
        self.kind(rule) == Kind::Pass
    }

    fn reset(&self, arena: &mut Arena) {
        arena.nodes.clear();
    }

    fn trace_support(
        &self,
        problem: &Problem<GridState>,
        max_depth: usize,
    ) -> Option<TraceSupport> {
        self.support_on_sides(problem.examples.iter().map(|e| e.input.size), max_depth)
    }

    fn meaning(&self, ask: &MeaningRequest<'_, '_, Self>, out: &mut [Step]) -> bool {
        self.meaning_of(ask, out)
    }
}
