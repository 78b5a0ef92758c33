//! Karel as a [`tracesynth_engine::Domain`]: the engine searches a Karel grammar, compiles its
//! candidates to flat code part by part, and runs them under a semantics preset.

use crate::language::code::Op;
use crate::language::compose::Part;
use crate::language::grammar::KarelGrammar;
use crate::language::interp::{run_in_place, Observer, Outcome};
use crate::language::semantics::Semantics;
use crate::language::world::World;
use std::cell::RefCell;
use std::hash::Hasher;
use std::ops::ControlFlow;
use tracesynth_engine::{Domain, MeaningRequest, Problem, Step, TraceSupport};
use tracesynth_grammar::{Grammar, NonterminalId, RuleId};

/// A Karel grammar and the semantics its candidates run under.
///
/// Candidates are compiled with [`KarelGrammar::compose`] into one code buffer per bank: a
/// program's code is its children's code copied after its own op, so no tree is built. A
/// candidate has an output only when its run finishes: a crash or a reached budget leaves no
/// output, so such a candidate never solves a problem. Runs reuse a per-thread scratch world,
/// so a step callback must not itself run a Karel candidate.
///
/// For observational equivalence ([`Domain::observe`]) a block or statement is run from each
/// context and compared by its every state, its final state and whether it finished; a
/// condition by its value in each context; actions and REPEAT counts are not compared.
#[derive(Clone, Debug, PartialEq)]
pub struct KarelDomain {
    /// The grammar the engine enumerates.
    pub grammar: KarelGrammar,
    /// The semantics candidates run under.
    pub semantics: Semantics,
}

thread_local! {
    /// The world candidates run in, reset from each example's input: runs allocate nothing
    /// once it has grown to the largest world seen on this thread.
    static SCRATCH: RefCell<Option<World>> = const { RefCell::new(None) };
}

/// Forwards each snapshot to the engine's step callback.
struct Steps<'a>(&'a mut dyn FnMut(&World));

impl Observer for Steps<'_> {
    fn changed(&mut self, world: &World) -> ControlFlow<()> {
        (self.0)(world);
        ControlFlow::Continue(())
    }
}

impl KarelDomain {
    /// Runs `code` from `input` in the scratch world; whether it finished.
    fn run_code(&self, code: &[Op], input: &World, step: &mut dyn FnMut(&World)) -> bool {
        SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let world = scratch.get_or_insert_with(|| input.clone());
            world.clone_from(input);
            let stats = run_in_place(code, world, &self.semantics, &mut Steps(step));
            stats.outcome == Outcome::Finished
        })
    }
}

impl Domain for KarelDomain {
    type State = World;
    type Part = Part;
    type Arena = Vec<Op>;

    fn grammar(&self) -> &Grammar {
        self.grammar.grammar()
    }

    fn compose(&self, code: &mut Vec<Op>, rule: RuleId, children: &[Part]) -> Option<Part> {
        self.grammar.compose(rule, children, code)
    }

    /// A step moves or turns the hero, or changes the markers on its cell and maybe the bag,
    /// so the hero, direction, bag and the markers under the hero tell steps apart.
    fn fingerprint(&self, world: &World, hasher: &mut dyn Hasher) {
        let (row, col) = world.hero();
        hasher.write_u64(
            (row as u64) << 40
                | (col as u64) << 24
                | (world.direction() as u64) << 16
                | u64::from(world.markers()[world.hero_index()]),
        );
        hasher.write_u32(world.bag());
    }

    fn runs(&self, nt: NonterminalId) -> bool {
        self.grammar.runs(nt)
    }

    fn prints_as_child(&self, rule: RuleId) -> bool {
        self.grammar.prints_as_child(rule)
    }

    fn reset(&self, code: &mut Vec<Op>) {
        code.clear();
    }

    fn run(
        &self,
        code: &Vec<Op>,
        program: Part,
        input: &World,
        step: &mut dyn FnMut(&World),
    ) -> bool {
        match program {
            Part::Action(a) => self.run_code(&[Op::Act(a)], input, step),
            _ => self.run_code(program.code(code), input, step),
        }
    }

    fn trace_support(&self, problem: &Problem<World>, max_depth: usize) -> Option<TraceSupport> {
        let states = problem.examples.iter().flat_map(|e| &e.trace);
        self.support_through(states, max_depth)
    }

    fn meaning(&self, ask: &MeaningRequest<'_, '_, Self>, out: &mut [Step]) -> bool {
        self.meaning_of(ask, out)
    }

    fn observe(
        &self,
        code: &Vec<Op>,
        part: Part,
        contexts: &[&World],
        hasher: &mut dyn Hasher,
    ) -> bool {
        match part {
            Part::Code { .. } => {
                let ops = part.code(code);
                for context in contexts {
                    let mut steps = 0u64;
                    let finished = self.run_code(ops, context, &mut |w| {
                        self.fingerprint(w, hasher);
                        steps += 1;
                    });
                    hasher.write_u64(steps);
                    hasher.write_u8(u8::from(finished));
                }
                true
            }
            Part::Cond(c) => {
                for context in contexts {
                    hasher.write_u8(u8::from(c.holds(context)));
                }
                true
            }
            Part::Action(_) | Part::Count(_) => false,
        }
    }
}
