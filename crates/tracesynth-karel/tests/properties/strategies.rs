//! Strategies: programs built directly as ASTs, and worlds.

use crate::fixtures::GRAMMARS;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;
use tracesynth_karel::{
    Action, Block, Cond, Direction, GrammarStyle, KarelProgram, RandomWorld, Stmt, Test, World,
};

pub(crate) fn action() -> impl Strategy<Value = Action> + Clone {
    select(Action::ALL.to_vec())
}

pub(crate) fn cond(max_negations: u8) -> impl Strategy<Value = Cond> + Clone {
    (select(Test::ALL.to_vec()), 0..=max_negations)
        .prop_map(|(test, negations)| Cond { test, negations })
}

/// How blocks, REPEAT counts and NOTs are drawn.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    /// Thesis-shaped blocks: actions followed by one statement of any kind.
    thesis_blocks: bool,
    repeat: (u8, u8),
    max_negations: u8,
    /// Smallest block length for free-form blocks (0 allows empty blocks).
    min_block: usize,
}

/// Programs of the grammar's shape (they should all validate).
pub(crate) fn shape_of(gi: usize) -> Shape {
    let g = &GRAMMARS[gi];
    match g.style() {
        GrammarStyle::Thesis => Shape {
            thesis_blocks: true,
            repeat: g.repeat_range(),
            max_negations: 3,
            min_block: 1,
        },
        GrammarStyle::Standard => Shape {
            thesis_blocks: false,
            repeat: g.repeat_range(),
            max_negations: 1,
            min_block: usize::from(!g.empty_blocks()),
        },
    }
}

/// Programs of no grammar in particular: any sequence (empty ones too), REPEAT 0..=25, up to
/// three NOTs. Some belong to a given grammar, some do not.
pub(crate) const ANY_SHAPE: Shape = Shape {
    thesis_blocks: false,
    repeat: (0, 25),
    max_negations: 3,
    min_block: 0,
};

pub(crate) fn block(stmt: BoxedStrategy<Stmt>, shape: Shape) -> BoxedStrategy<Block> {
    if shape.thesis_blocks {
        (vec(action().prop_map(Stmt::Action), 0..3), stmt)
            .prop_map(|(mut b, last)| {
                b.push(last);
                b
            })
            .boxed()
    } else {
        vec(stmt, shape.min_block..4).boxed()
    }
}

pub(crate) fn stmt(shape: Shape) -> BoxedStrategy<Stmt> {
    action()
        .prop_map(Stmt::Action)
        .prop_recursive(4, 48, 4, move |inner| {
            let b = block(inner, shape);
            let c = cond(shape.max_negations);
            prop_oneof![
                (c.clone(), b.clone()).prop_map(|(c, b)| Stmt::If(c, b)),
                (c.clone(), b.clone(), b.clone()).prop_map(|(c, t, e)| Stmt::IfElse(c, t, e)),
                (c, b.clone()).prop_map(|(c, b)| Stmt::While(c, b)),
                (shape.repeat.0..=shape.repeat.1, b).prop_map(|(n, b)| Stmt::Repeat(n, b)),
            ]
        })
        .boxed()
}

pub(crate) fn program(shape: Shape) -> BoxedStrategy<KarelProgram> {
    block(stmt(shape), shape)
        .prop_map(|body| KarelProgram { body })
        .boxed()
}

/// A grammar index and a program of that grammar, built as an AST and filtered by `validate`.
pub(crate) fn grammar_and_program() -> impl Strategy<Value = (usize, KarelProgram)> {
    (0..GRAMMARS.len())
        .prop_flat_map(|gi| (Just(gi), program(shape_of(gi))))
        .prop_filter("program in its grammar", |(gi, p)| {
            GRAMMARS[*gi].validate(p).is_ok()
        })
}

// World strategies.

pub(crate) fn marker_count() -> impl Strategy<Value = u8> {
    prop_oneof![4 => Just(0u8), 2 => 1u8..=9, 1 => 10u8..=255, 1 => Just(u8::MAX)]
}

pub(crate) fn any_bag() -> BoxedStrategy<u32> {
    prop_oneof![Just(0u32), 1u32..=20, any::<u32>(), Just(u32::MAX)].boxed()
}

/// Arbitrary valid worlds: any size up to `max_side` square, walls, 0..=255 markers on open
/// cells, the hero on any open cell (markers under it included), any direction, `bag`.
pub(crate) fn arb_world(max_side: usize, bag: BoxedStrategy<u32>) -> impl Strategy<Value = World> {
    (1..=max_side, 1..=max_side, select(vec![0.0, 0.2, 0.5, 0.9]))
        .prop_flat_map(move |(rows, cols, wall_prob)| {
            let n = rows * cols;
            (
                Just((rows, cols)),
                vec(prop::bool::weighted(wall_prob), n),
                vec(marker_count(), n),
                0..n,
                select(Direction::ALL.to_vec()),
                bag.clone(),
            )
        })
        .prop_map(|((rows, cols), mut walls, mut markers, hero, dir, bag)| {
            walls[hero] = false;
            for (m, &wall) in markers.iter_mut().zip(&walls) {
                if wall {
                    *m = 0;
                }
            }
            World::from_parts(
                rows,
                cols,
                walls,
                markers,
                (hero / cols, hero % cols),
                dir,
                bag,
            )
            .expect("the strategy builds valid worlds")
        })
}

pub(crate) fn random_params(max_side: usize) -> impl Strategy<Value = RandomWorld> {
    (
        1..=max_side,
        1..=max_side,
        prop_oneof![Just(0.0), Just(1.0), Just(0.1), 0.0..=1.0f64],
        0u32..=100,
        0u32..=155,
    )
        .prop_map(|(rows, cols, wall_prob, lo, extra)| RandomWorld {
            rows,
            cols,
            wall_prob,
            markers: (lo, lo + extra),
        })
}
