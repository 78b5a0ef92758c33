//! Karel benchmark datasets: a versioned JSON format, validated on read, written atomically.
//!
//! A dataset is one JSON document (schema: `envs/karel/dataset.schema.json`):
//!
//! ```text
//! { "domain": "karel", "version": 2,
//!   "generator": { ...the parameters that made it, or null... },
//!   "source": { ...where a set made otherwise comes from (optional)... },
//!   "problems": [ { "id": "d6-000", "grammar": "thesis", "semantics": "thesis",
//!                   "program": "(move; ...)", "depth": 6,
//!                   "examples": [ { "input": W, "trace": [W, ...], "output": W } ],
//!                   "held_out": [ { "input": W, "output": W } ] } ] }
//! ```
//!
//! This is the shared dataset file format of [`tracesynth_harness::dataset_file`]; files
//! that say `"format": "tracesynth-karel-dataset"` instead of `"domain": "karel"` (as this
//! format's files did before it was shared) read too.
//!
//! Every world `W` is a string in the ASCII world format ([`World::from_ascii`]), the grid the
//! thesis shows an LLM. A trace runs from the input to the output by the thesis' snapshot rule.
//! `depth` is the reference program's [depth](tracesynth_grammar#depth) as the thesis counts
//! it: the number of nodes on the longest root-to-leaf path of its grammar tree, so the
//! thesis' four-action sequences have depth 6. Held-out worlds are never shown to the
//! synthesizer; they test whether a found program transfers.
//!
//! Version 2 counts depth so and lists the generator's action targets (`"actions": [3, 4]`,
//! each a minimum); version 1 counted depth from the root at 0 and had one exact target, and
//! is refused rather than read with depths off by one.
//!
//! Reading checks everything a search relies on and names the problem and field of the first
//! fault: known grammar and semantics, a program that parses (line and column) and has the
//! stated depth, worlds that parse, traces that start at the input and end at the output, and a
//! reference program that reproduces every trace and held-out output under the semantics. A
//! problem set written by another tool in this format runs as it is.
//!
//! ```
//! use tracesynth_karel::{Dataset, Generator};
//! let params = Generator { depths: vec![6], per_depth: 2, ..Generator::default() };
//! let data = tracesynth_karel::generate(&params).unwrap();
//! let text = data.to_json();
//! let back = Dataset::from_json(&text).unwrap();
//! assert_eq!(back, data);
//! assert_eq!(back.problems[0].id, "d6-000");
//! let bad = text.replacen("\"depth\": 6", "\"depth\": 5", 1);
//! let err = Dataset::from_json(&bad).unwrap_err().to_string();
//! assert!(err.contains("problem 0 (\"d6-000\"), depth"), "{err}");
//! ```

use crate::benchmark::generate::Generator;
use crate::language::ast::KarelProgram;
use crate::language::error::KarelError;
use crate::language::grammar::KarelGrammar;
use crate::language::interp::{execute, execute_code, execute_traced, snapshot_bytes, Outcome};
use crate::language::semantics::Semantics;
use crate::language::syntax::parse;
use crate::language::world::World;
use crate::KarelDomain;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tracesynth_engine::{Example, MatchMode, Problem};
pub use tracesynth_harness::Source;
use tracesynth_harness::{At, DatasetFile, ExampleText, HeldOutText, ProblemCodec, Shipped};

/// The `domain` field of every Karel dataset.
pub const DATASET_DOMAIN: &str = "karel";

/// The `format` field Karel datasets had before the dataset format was shared by every
/// domain (they still read).
pub const DATASET_FORMAT: &str = "tracesynth-karel-dataset";

/// The dataset version this crate reads and writes.
pub const DATASET_VERSION: u32 = 2;

/// The standard set, as shipped in `envs/karel/benchmark.json`.
static STANDARD: Shipped<Dataset> =
    Shipped::new(include_str!("../../../../envs/karel/benchmark.json"));

/// The thesis' own problem set, converted, as shipped in `envs/karel/thesis-benchmark.json`.
static THESIS: Shipped<Dataset> =
    Shipped::new(include_str!("../../../../envs/karel/thesis-benchmark.json"));

/// Problems drawn the way PyPI `karel` 1.3.0 draws them (`random_code(stmt_max_depth=3)`), by
/// `tracesynth dataset karel-package --kind shallow`, shipped in
/// `envs/karel/karel-package-shallow.json`.
static KAREL_PACKAGE_SHALLOW: Shipped<Dataset> = Shipped::new(include_str!(
    "../../../../envs/karel/karel-package-shallow.json"
));

/// The same with `random_code(stmt_max_depth=5)` and at least 22 tokens, shipped in
/// `envs/karel/karel-package-deep.json`.
static KAREL_PACKAGE_DEEP: Shipped<Dataset> = Shipped::new(include_str!(
    "../../../../envs/karel/karel-package-deep.json"
));

/// The names of the sets shipped in the library, for [`Dataset::named`].
pub const SHIPPED: [&str; 4] = [
    "standard",
    "thesis",
    "karel-package-shallow",
    "karel-package-deep",
];

/// A set of Karel synthesis problems.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// The generator parameters that made the set, when it was generated.
    pub generator: Option<Generator>,
    /// Where a set made otherwise comes from, when it says.
    pub source: Option<Source>,
    /// The problems, in order.
    pub problems: Vec<BenchmarkProblem>,
}

/// One benchmark problem: demonstrations of a reference program, and held-out worlds.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkProblem {
    /// Unique within its dataset.
    pub id: String,
    /// The grammar programs are searched in.
    pub grammar: KarelGrammar,
    /// The semantics the traces were made under.
    pub semantics: Semantics,
    /// The reference program.
    pub program: KarelProgram,
    /// The reference program's [depth](tracesynth_grammar#depth) (a leaf has depth 1).
    pub depth: usize,
    /// The demonstrations the synthesizer sees.
    pub examples: Vec<Example<World>>,
    /// Worlds the synthesizer never sees, with the reference program's output on each.
    pub held_out: Vec<HeldOut>,
}

/// A held-out world and the reference program's output on it.
pub type HeldOut = tracesynth_harness::HeldOut<World>;

impl BenchmarkProblem {
    /// The grammar and semantics a search runs in.
    pub fn domain(&self) -> KarelDomain {
        KarelDomain {
            grammar: self.grammar.clone(),
            semantics: self.semantics.clone(),
        }
    }

    /// The engine's problem: the demonstrations under `match_mode`.
    pub fn problem(&self, match_mode: MatchMode) -> Problem<World> {
        Problem::new(self.examples.clone(), match_mode)
    }

    /// The fraction of held-out worlds on which `program` finishes in the reference output;
    /// `None` when the problem has no held-out worlds.
    pub fn transfer(&self, program: &KarelProgram) -> Option<f64> {
        tracesynth_harness::transfer(&self.held_out, |h| {
            let run = execute(program, &h.input, &self.semantics, false);
            run.outcome == Outcome::Finished && run.final_world == h.output
        })
    }
}

/// Karel's problems in the shared dataset file format.
struct KarelProblems;

impl ProblemCodec for KarelProblems {
    type Problem = BenchmarkProblem;
    type Raw = RawProblem;
    type Generator = Generator;
    type Error = KarelError;
    const DOMAIN: &'static str = DATASET_DOMAIN;
    const LEGACY_FORMAT: Option<&'static str> = Some(DATASET_FORMAT);
    const VERSION: u32 = DATASET_VERSION;
    const WHAT: &'static str = "dataset";
    const VERSION_1: &'static str =
        "counted depth from the root at 0 and had one exact action target";
    const HAS_SOURCE: bool = true;

    fn read(raw: RawProblem, at: At<'_, KarelError>) -> Result<BenchmarkProblem, KarelError> {
        let grammar =
            KarelGrammar::by_name(&raw.grammar).map_err(|e| at("grammar", e.to_string()))?;
        let semantics =
            Semantics::by_name(&raw.semantics).map_err(|e| at("semantics", e.to_string()))?;
        let program = parse(&raw.program, &grammar).map_err(|e| at("program", e.to_string()))?;
        let depth = grammar
            .to_tree(&program)
            .map_err(|e| at("program", e.to_string()))?
            .depth();
        if depth != raw.depth {
            return Err(at(
                "depth",
                format!("the program has depth {depth}, not {}", raw.depth),
            ));
        }
        if raw.examples.is_empty() {
            return Err(at(
                "examples",
                "a problem needs at least one example".into(),
            ));
        }
        let world = |text: &str| World::from_ascii(text).map_err(|e| e.to_string());
        let code = program.compile();
        let mut examples = Vec::with_capacity(raw.examples.len());
        for (j, e) in raw.examples.iter().enumerate() {
            let example = e.read(j, world, at)?;
            // Recording no more states than the file's trace bounds the run's memory by the file's.
            let room = example.trace.len() * snapshot_bytes(&example.input);
            let run = execute_traced(&code, &example.input, &semantics, room);
            if run.outcome != Outcome::Finished || run.trace != example.trace {
                return Err(at(
                    &format!("examples[{j}]"),
                    format!(
                        "the program does not reproduce this trace under the {} semantics",
                        semantics.name
                    ),
                ));
            }
            examples.push(example);
        }
        let mut held_out = Vec::with_capacity(raw.held_out.len());
        for (j, h) in raw.held_out.iter().enumerate() {
            let (input, output) = h.read(j, world, at)?;
            let run = execute_code(&code, &input, &semantics, false);
            if run.outcome != Outcome::Finished || run.final_world != output {
                return Err(at(
                    &format!("held_out[{j}]"),
                    "the program does not produce this output".into(),
                ));
            }
            held_out.push(HeldOut { input, output });
        }
        Ok(BenchmarkProblem {
            id: raw.id,
            grammar,
            semantics,
            program,
            depth: raw.depth,
            examples,
            held_out,
        })
    }

    fn write(p: &BenchmarkProblem) -> RawProblem {
        RawProblem {
            id: p.id.clone(),
            grammar: p.grammar.name().to_string(),
            semantics: p.semantics.name.clone(),
            program: p.program.to_string(),
            depth: p.depth,
            examples: (p.examples.iter())
                .map(|e| ExampleText::write(e, World::to_ascii))
                .collect(),
            held_out: (p.held_out.iter())
                .map(|h| HeldOutText::write(&h.input, &h.output, World::to_ascii))
                .collect(),
        }
    }

    fn invalid(message: String) -> KarelError {
        KarelError::invalid(message)
    }
}

impl Dataset {
    fn of_file(file: DatasetFile<KarelProblems>) -> Dataset {
        Dataset {
            generator: file.generator,
            source: file.source,
            problems: file.problems,
        }
    }
}

/// A problem as the file spells it.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    id: String,
    grammar: String,
    semantics: String,
    program: String,
    depth: usize,
    examples: Vec<ExampleText>,
    #[serde(default)]
    held_out: Vec<HeldOutText>,
}

impl Dataset {
    /// Reads and validates a dataset; the error names the problem and field at fault.
    pub fn from_json(text: &str) -> Result<Dataset, KarelError> {
        DatasetFile::<KarelProblems>::from_json(text).map(Dataset::of_file)
    }

    /// The dataset as JSON (worlds in the ASCII format).
    pub fn to_json(&self) -> String {
        DatasetFile::<KarelProblems>::json(
            self.generator.as_ref(),
            self.source.as_ref(),
            &self.problems,
        )
    }

    /// The standard set shipped in `envs/karel/benchmark.json` (embedded in the library): 150
    /// problems, 50 at each of the thesis' depths 6, 7 and 8, made by [`Generator::default`]. It is read
    /// and checked once per process; later calls copy it.
    pub fn standard() -> Dataset {
        STANDARD.get(Dataset::from_json)
    }

    /// The thesis' own problem set (its `karel_dataset_experiments.jls`, converted by
    /// `tracesynth dataset import-thesis`), shipped in `envs/karel/thesis-benchmark.json` and
    /// embedded in the library: every world a demonstration, none held out; [`Dataset::source`]
    /// says what converting it changed and which problems it could not represent. It is read
    /// and checked once per process; later calls copy it.
    pub fn thesis() -> Dataset {
        THESIS.get(Dataset::from_json)
    }

    /// A shipped set by name (one of [`SHIPPED`]): besides [`Dataset::standard`] and
    /// [`Dataset::thesis`], `"karel-package-shallow"` and `"karel-package-deep"`, 60 problems
    /// each drawn the way PyPI `karel` 1.3.0 draws them (`tracesynth dataset karel-package`;
    /// grammar and semantics `karel`, five demonstrations and five held-out worlds each;
    /// [`Dataset::source`] records the seed and how they were drawn). Each is read and checked
    /// once per process; later calls copy it.
    pub fn named(name: &str) -> Result<Dataset, KarelError> {
        match name {
            "standard" => Ok(Dataset::standard()),
            "thesis" => Ok(Dataset::thesis()),
            "karel-package-shallow" => Ok(KAREL_PACKAGE_SHALLOW.get(Dataset::from_json)),
            "karel-package-deep" => Ok(KAREL_PACKAGE_DEEP.get(Dataset::from_json)),
            _ => Err(KarelError::invalid(format!(
                "no shipped dataset {name:?}; known: {}",
                SHIPPED.join(", ")
            ))),
        }
    }

    /// Reads a dataset file.
    pub fn load(path: &Path) -> Result<Dataset, KarelError> {
        DatasetFile::<KarelProblems>::load(path).map(Dataset::of_file)
    }

    /// Writes the dataset to `path` atomically: to a temporary file beside it, then renamed.
    pub fn save(&self, path: &Path) -> Result<(), KarelError> {
        write_atomically(path, self.to_json().as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so
/// that readers see the old file or the new one, never a part.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), KarelError> {
    tracesynth_harness::write_atomically(path, bytes).map_err(|e| KarelError::invalid(e.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> String {
        let params = Generator {
            depths: vec![6],
            per_depth: 2,
            ..Generator::default()
        };
        crate::generate(&params).unwrap().to_json()
    }

    /// The error reading `text`, or "" when it reads.
    fn error(text: &str) -> String {
        Dataset::from_json(text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    }

    #[test]
    fn the_standard_set_has_50_problems_per_depth() {
        let data = Dataset::standard();
        assert_eq!(data.problems.len(), 150);
        for depth in [6, 7, 8] {
            assert_eq!(
                data.problems.iter().filter(|p| p.depth == depth).count(),
                50
            );
        }
        assert_eq!(data.generator, Some(Generator::default()));
        assert_eq!(data.source, None);
    }

    #[test]
    fn the_thesis_set_has_its_provenance_and_no_held_out_worlds() {
        let data = Dataset::named("thesis").unwrap();
        let source = data
            .source
            .as_ref()
            .expect("a converted set says where it comes from");
        assert_eq!(source.commit, "fa18c5c8");
        assert!(source.path.ends_with("karel_dataset_experiments.jls"));
        assert_eq!(data.generator, None);
        let (first, last) = (&data.problems[0], data.problems.last().unwrap());
        assert_eq!((first.id.as_str(), last.id.as_str()), ("t6-000", "t8-049"));
        for p in &data.problems {
            assert_eq!((p.examples.len(), p.held_out.len()), (5, 0), "{}", p.id);
            assert_eq!(p.transfer(&p.program), None);
        }
        // Saving writes the provenance back; a set without one writes no `source` field.
        assert_eq!(Dataset::from_json(&data.to_json()).unwrap(), data);
        assert!(!Dataset::standard().to_json().contains("\"source\""));
        let unknown = Dataset::named("nope").unwrap_err().to_string();
        assert!(
            unknown.contains("standard, thesis, karel-package-shallow, karel-package-deep"),
            "{unknown}"
        );
    }

    #[test]
    fn the_karel_package_sets_have_60_problems_of_5_and_5_worlds() {
        for (name, kind) in [
            ("karel-package-shallow", "shallow"),
            ("karel-package-deep", "deep"),
        ] {
            let data = Dataset::named(name).unwrap();
            assert_eq!(data.problems.len(), 60, "{name}");
            assert_eq!(data.generator, None);
            let source = data.source.as_ref().expect("the set says how it was drawn");
            assert_eq!(source.commit, "karel==1.3.0");
            let command =
                format!("tracesynth dataset karel-package --kind {kind} --count 60 --seed");
            assert!(
                source.converted_by.starts_with(&command),
                "{}",
                source.converted_by
            );
            for (i, p) in data.problems.iter().enumerate() {
                assert_eq!(p.id, format!("{kind}-{i:03}"));
                assert_eq!(
                    (p.grammar.name(), p.semantics.name.as_str()),
                    ("karel", "karel")
                );
                assert_eq!((p.examples.len(), p.held_out.len()), (5, 5), "{}", p.id);
                assert_eq!(p.transfer(&p.program), Some(1.0), "{}", p.id);
                let changed: Vec<usize> = p.examples.iter().map(|e| e.trace.len() - 1).collect();
                assert!(changed.iter().filter(|&&n| n > 0).count() >= 3, "{}", p.id);
                assert!(changed.iter().any(|&n| n >= 3), "{}", p.id);
                for e in &p.examples {
                    assert_eq!((e.input.rows(), e.input.cols()), (6, 6), "{}", p.id);
                }
            }
            assert_eq!(Dataset::from_json(&data.to_json()).unwrap(), data);
        }
    }

    #[test]
    fn faults_are_named_by_problem_and_field() {
        let text = small();
        assert_eq!(error(&text), "");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let with = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut v = v.clone();
            edit(&mut v);
            error(&v.to_string())
        };
        use serde_json::json;
        let cases: Vec<(String, &str)> = vec![
            (with(&|v| v["version"] = json!(3)), "version 3 is not supported"),
            (with(&|v| v["version"] = json!(1)), "version 1 counted depth from the root at 0"),
            (with(&|v| v["format"] = json!("other")), "format is \"other\""),
            (with(&|v| v["problems"][0]["grammar"] = json!("lisp")), "problem 0 (\"d6-000\"), grammar"),
            (with(&|v| v["problems"][0]["semantics"] = json!("x")), "problem 0 (\"d6-000\"), semantics"),
            (with(&|v| v["problems"][1]["program"] = json!("(move; ")), "problem 1 (\"d6-001\"), program: line 1"),
            (with(&|v| v["problems"][1]["depth"] = json!(7)), "problem 1 (\"d6-001\"), depth: the program has depth 6, not 7"),
            (with(&|v| v["problems"][1]["id"] = json!("d6-000")), "problem 1 (\"d6-000\"), id"),
            (with(&|v| v["problems"][0]["extra"] = json!(1)), "problem 0 (\"d6-000\"), fields: unknown field `extra`"),
            (with(&|v| v["problems"][0]["examples"] = json!([])), "problem 0 (\"d6-000\"), examples: a problem needs"),
            (with(&|v| v["problems"][0]["examples"][0]["input"] = json!("#####\n#>..#\n")), "problem 0 (\"d6-000\"), examples[0].input: line"),
            (with(&|v| v["problems"][0]["examples"][2]["trace"][1] = json!("##\n")), "problem 0 (\"d6-000\"), examples[2].trace[1]"),
            (
                with(&|v| {
                    // A state repeated: no run's trace has that, whatever its length.
                    let t = v["problems"][0]["examples"][1]["trace"].as_array_mut().unwrap();
                    t.insert(1, t[0].clone());
                }),
                "problem 0 (\"d6-000\"), examples[1]: the program does not reproduce",
            ),
            (
                with(&|v| v["problems"][0]["examples"][3]["trace"].as_array_mut().unwrap().truncate(1)),
                "problem 0 (\"d6-000\"), examples[3].trace: the trace must start with the input and end with the output",
            ),
            (
                with(&|v| v["problems"][1]["held_out"][2]["output"] = v["problems"][1]["held_out"][3]["input"].clone()),
                "problem 1 (\"d6-001\"), held_out[2]: the program does not produce",
            ),
            (with(&|v| v["problems"][1].as_object_mut().unwrap().remove("depth").map(drop).unwrap()), "problem 1 (\"d6-001\"), fields: missing field `depth`"),
            (error("{"), "not a dataset"),
        ];
        for (e, expected) in cases {
            let e = if expected == "not a dataset" {
                error("{")
            } else {
                e
            };
            assert!(e.contains(expected), "expected {expected:?} in {e:?}");
        }
    }

    #[test]
    fn saving_is_atomic_and_round_trips() {
        let dir = std::env::temp_dir().join(format!("tracesynth-dataset-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("set.json");
        let data = Dataset::from_json(&small()).unwrap();
        data.save(&path).unwrap();
        assert_eq!(Dataset::load(&path).unwrap(), data);
        let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "no temporary file is left");
        let missing = Dataset::load(&dir.join("nope.json"))
            .unwrap_err()
            .to_string();
        assert!(missing.contains("cannot read"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
