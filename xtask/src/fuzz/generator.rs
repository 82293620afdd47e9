//! Random models as model-language source text, from the language's grammar (its reference,
//! `docs/language.md`; `syntax/src/parse/`), with a seeded PRNG: valid models (positive
//! definite T and an equilibrium at the operating point by construction), near-valid mutations
//! of them, and textual mutations of the workspace's own `model!` sources.
//!
//! Every case is a whole Rust file holding one `model! { … }`, as `cargo xtask generate` reads
//! them, and records what the toolkit ought to do with it ([`Expect`]).

use rand::rngs::StdRng;
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};

/// What the toolkit ought to do with a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Expect {
    /// Valid by construction: generation should succeed and the code compile and agree.
    Success,
    /// Anything but a panic, a crash, a hang or accepted code that does not compile or disagrees.
    Any,
    /// Either the language or the derivation must reject it.
    Error,
    /// The language must reject it, with a spanned error.
    LanguageError,
}

impl Expect {
    pub fn name(self) -> &'static str {
        match self {
            Expect::Success => "success",
            Expect::Any => "any",
            Expect::Error => "an error",
            Expect::LanguageError => "a language error",
        }
    }

    /// The expectation of a case with both mutations: the stricter rejection wins.
    fn and(self, other: Expect) -> Expect {
        match (self, other) {
            (Expect::Success, other) | (other, Expect::Success) => other,
            (a, b) => a.max(b),
        }
    }
}

/// One fuzz case.
pub struct Case {
    pub index: usize,
    /// What it is: `valid`, `near-valid: typo`, `workspace SimplePendulum: delete token`.
    pub kind: String,
    /// A whole Rust source file.
    pub source: String,
    pub expect: Expect,
}

/// The `model!` invocations of the workspace, as text (`model! { … }` through its brace).
pub struct WorkspaceModel {
    pub name: String,
    pub text: String,
}

/// The case `index` of the run seeded `seed`; the same pair always gives the same case.
pub fn case(seed: u64, index: usize, workspace: &[WorkspaceModel]) -> Case {
    let mut rng = StdRng::seed_from_u64(mix(seed, index as u64, 0x6d6f_6465_6c73));
    let roll = rng.random_range(0..100);
    let (kind, text, expect) = if roll < 45 || (roll >= 75 && workspace.is_empty()) {
        let mut generator = Generator::new(&mut rng, index);
        let mut spec = generator.valid();
        // From a stream of its own, so that the other cases stay what they were.
        spec.family = mix(seed, index as u64, 0x6661_6d69_6c79).is_multiple_of(5);
        let expect = if spec.analysis { Expect::Any } else { Expect::Success };
        let kind = if spec.hostile {
            "valid (hostile names)"
        } else if spec.constrained {
            "valid (constrained)"
        } else if spec.analysis {
            "valid (analysis)"
        } else {
            "valid"
        };
        (kind.to_string(), spec.render(), expect)
    } else if roll < 75 {
        let mut generator = Generator::new(&mut rng, index);
        let mut spec = generator.valid();
        spec.family = mix(seed, index as u64, 0x6661_6d69_6c79).is_multiple_of(5);
        let mut labels = Vec::new();
        let mut expect = Expect::Success;
        let count = if generator.rng.random_bool(0.2) { 2 } else { 1 };
        // Mutations that are errors only for a constant-coefficient linearisation.
        let mut linearisation_error = false;
        for _ in 0..count {
            let (label, this) = generator.mutate(&mut spec);
            linearisation_error |= matches!(
                label.as_str(),
                "not an equilibrium"
                    | "time in T with an operating point"
                    | "time-dependent stiffness (periodic linearisation)"
            );
            labels.push(label);
            expect = expect.and(this);
        }
        // A point off equilibrium, or time in the linear matrices, is an error only where the
        // model is linearised with constant coefficients: not once a later mutation declares
        // `operating_point { none }`, and not with periodic coefficients, where the point is a
        // reference motion whose residual forces the linear system.
        let unlinearised =
            spec.operating_point.as_ref().is_some_and(|entries| entries.first().map(String::as_str) == Some("none"));
        let periodic = spec.extra.iter().any(|section| section.starts_with("period"));
        if linearisation_error && expect == Expect::Error && (unlinearised || periodic) {
            expect = Expect::Any;
        }
        if spec.analysis && expect == Expect::Success {
            expect = Expect::Any;
        }
        (format!("near-valid: {}", labels.join(" + ")), spec.render(), expect)
    } else {
        let model =
            workspace.choose(&mut rng).map(|model| (model.name.clone(), model.text.clone())).unwrap_or_default();
        let mut text = model.1;
        let mut labels = Vec::new();
        let count = rng.random_range(1..=3);
        for _ in 0..count {
            labels.push(mutate_text(&mut rng, &mut text));
        }
        (format!("workspace {}: {}", model.0, labels.join(" + ")), text, Expect::Any)
    };
    let source = if text.trim_start().starts_with("lagrange_runtime::model!") {
        format!("//! Fuzz case {index} ({kind}).\n\n{text}\n")
    } else {
        format!("//! Fuzz case {index} ({kind}).\n\nlagrange_runtime::{text}\n")
    };
    Case { index, kind, source, expect }
}

/// SplitMix64 of the three numbers: independent streams per case and purpose.
pub fn mix(a: u64, b: u64, c: u64) -> u64 {
    let mut z = a.wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ b.wrapping_add(0xbf58_476d_1ce4_e5b9).rotate_left(17)
        ^ c.wrapping_mul(0x94d0_49bb_1331_11eb);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A model under construction, section by section, as text.
#[derive(Clone, Default)]
struct Spec {
    name: String,
    docs: String,
    coordinates: Vec<String>,
    parameters: Vec<String>,
    inputs: Vec<String>,
    lets: Vec<(String, String)>,
    kinetic: Vec<String>,
    potential: Vec<String>,
    dissipation: Vec<String>,
    forces: Vec<(String, String)>,
    /// `None`: no section; `Some(entries)`; `["none"]` for `operating_point { none }`.
    operating_point: Option<Vec<String>>,
    /// Whole extra sections (analysis, small parameter).
    extra: Vec<String>,
    /// Sections rendered out of the usual order.
    shuffled: bool,
    /// Rendered as a family (`pub struct Name { … }` holding the last sections, or declared
    /// first and given them in a later `Name { … }`), with a twin variant of the same sections.
    family: bool,
    hostile: bool,
    analysis: bool,
    /// Constrained by construction (holonomic or rolling constraints that hold at the
    /// operating point and have independent rows).
    constrained: bool,
    /// Whether time may appear (no operating point).
    time_allowed: bool,
    /// The steady-spin coordinate and the solved one, which other terms avoid.
    spinning: Option<usize>,
    solved: Option<usize>,
}

impl Spec {
    fn render(&self) -> String {
        let mut declarations = Vec::new();
        let list = |keyword: &str, names: &[String], documented: bool| {
            let items: Vec<String> = names
                .iter()
                .map(|name| {
                    if documented {
                        format!("\n        /// The {name}.\n        {name},")
                    } else {
                        format!("{name}, ")
                    }
                })
                .collect();
            if documented {
                format!("    {keyword} {{{}\n    }}\n", items.concat())
            } else {
                format!("    {keyword} {{ {} }}\n", items.concat().trim_end_matches([',', ' ']))
            }
        };
        declarations.push(list("coordinates", &self.coordinates, self.name.len().is_multiple_of(3)));
        declarations.push(list("parameters", &self.parameters, self.name.len().is_multiple_of(2)));
        if !self.inputs.is_empty() {
            declarations.push(list("inputs", &self.inputs, false));
        }
        let mut body = String::new();
        if self.shuffled {
            declarations.reverse();
        }
        let mut energies = Vec::new();
        energies.push(format!("    kinetic = {};\n", join_terms(&self.kinetic)));
        if !self.potential.is_empty() {
            energies.push(format!("    potential = {};\n", join_terms(&self.potential)));
        }
        if !self.dissipation.is_empty() {
            energies.push(format!("    dissipation = {};\n", join_terms(&self.dissipation)));
        }
        if self.shuffled {
            energies.reverse();
        }
        let forces = if self.forces.is_empty() {
            String::new()
        } else {
            format!(
                "    forces {{ {} }}\n",
                self.forces
                    .iter()
                    .map(|(coordinate, force)| format!("{coordinate}: {force}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let operating_point = match &self.operating_point {
            None => String::new(),
            Some(entries) => format!("    operating_point {{ {} }}\n", entries.join(", ")),
        };
        if self.shuffled {
            body.push_str(&operating_point);
        }
        for declaration in &declarations {
            body.push_str(declaration);
        }
        for (name, value) in &self.lets {
            body.push_str(&format!("    let {name} = {value};\n"));
        }
        for energy in &energies {
            body.push_str(energy);
        }
        // A family of one variant holds the last sections in the variant: the same model.
        let mut own = String::new();
        own.push_str(&forces);
        if !self.shuffled {
            own.push_str(&operating_point);
        }
        for section in &self.extra {
            own.push_str(&format!("    {section}\n"));
        }
        if self.family {
            let own: String = own.lines().map(|line| format!("    {line}\n")).collect();
            // A twin declared last with a copy of the same sections: the case's model must not
            // take them too (the fuzz child generates the first variant, the case's own).
            let twin = format!("    /// A twin of the case.\n    pub struct {}Twin {{\n{own}    }}\n", self.name);
            // Declared after the shared sections with its own, or declared first (empty) and
            // given its own in a later `Name { … }` block: the same model either way.
            if self.docs.len().is_multiple_of(2) {
                format!(
                    "lagrange_runtime::model! {{\n{body}    /// {}\n    pub struct {} {{\n{own}    }}\n{twin}}}",
                    self.docs, self.name
                )
            } else {
                format!(
                    "lagrange_runtime::model! {{\n    /// {}\n    pub struct {} {{}}\n{body}    {} {{\n{own}    }}\n{twin}}}",
                    self.docs, self.name, self.name
                )
            }
        } else {
            format!("lagrange_runtime::model! {{\n    /// {}\n    pub struct {};\n{body}{own}}}", self.docs, self.name)
        }
    }
}

fn join_terms(terms: &[String]) -> String {
    if terms.is_empty() {
        return "0".into();
    }
    let mut out = terms[0].clone();
    for term in &terms[1..] {
        match term.strip_prefix('-') {
            Some(rest) if !rest.starts_with(['-', ' ']) => {
                out.push_str(" - ");
                out.push_str(rest);
            }
            _ => {
                out.push_str(" + ");
                out.push_str(term);
            }
        }
    }
    out
}

const COORDINATE_NAMES: [&str; 16] =
    ["q1", "q2", "q3", "q4", "theta", "phi", "psi", "x", "y", "z", "r", "alpha", "beta", "s", "xi", "eta"];
const PARAMETER_NAMES: [&str; 20] = [
    "m", "k", "l", "g", "c", "m1", "m2", "k1", "k2", "l1", "l2", "c1", "c2", "inertia", "j", "b", "a", "mu", "kappa",
    "h",
];
const INPUT_NAMES: [&str; 6] = ["u1", "u2", "u3", "torque", "force", "f"];
/// Names that collide with what generated code declares or uses (locals, arguments, types, the
/// mangled names of the CAS bridge): a valid model may use them all.
const HOSTILE_NAMES: [&str; 34] = [
    "q",
    "u",
    "t_",
    "x_dot",
    "q_dot",
    "mass_matrix",
    "forcing",
    "f64",
    "self_",
    "model",
    "lagrange_runtime",
    "nalgebra",
    "SVector",
    "SMatrix",
    "Ok",
    "Err",
    "Some",
    "None",
    "Result",
    "Error",
    "std",
    "core",
    "main",
    "mass",
    "tmp",
    "q0",
    "v0",
    "p0",
    "d0",
    "e0",
    "cpi",
    "cnu",
    "log",
    "x_ddot",
];
const HOSTILE_MODEL_NAMES: [&str; 10] =
    ["Model", "Error", "Result", "SVector", "Mechanical", "StateSpace", "Linearized", "Option", "String", "Vec"];

/// The elementary functions; each model draws a palette of them, so that a bug in one does not
/// hide every other finding in the models that use it.
const FUNCTIONS: [&str; 6] = ["sin", "cos", "tan", "exp", "sqrt", "ln"];

struct Generator<'a> {
    rng: &'a mut StdRng,
    palette: Vec<&'static str>,
    spec: Spec,
    used: Vec<String>,
    counter: usize,
}

impl<'a> Generator<'a> {
    fn new(rng: &'a mut StdRng, index: usize) -> Generator<'a> {
        let spec = Spec { name: format!("Fuzz{index}"), docs: format!("Fuzz case {index}."), ..Spec::default() };
        let palette = if rng.random_bool(0.4) {
            FUNCTIONS.to_vec()
        } else {
            FUNCTIONS.iter().copied().filter(|_| rng.random_bool(0.5)).collect()
        };
        Generator { rng, palette, spec, used: Vec::new(), counter: 0 }
    }

    fn fresh(&mut self, pool: &[&str], hostile: bool) -> String {
        for _ in 0..50 {
            let name = if hostile && self.rng.random_bool(0.5) {
                HOSTILE_NAMES.choose(self.rng).copied().unwrap_or("h0")
            } else {
                pool.choose(self.rng).copied().unwrap_or("n0")
            };
            if !self.used.iter().any(|used| used == name) {
                self.used.push(name.to_string());
                return name.to_string();
            }
        }
        self.counter += 1;
        let name = format!("n{}", self.counter);
        self.used.push(name.clone());
        name
    }

    /// A parameter: an existing one or (up to 8) a new one.
    fn parameter(&mut self) -> String {
        if self.spec.parameters.is_empty() || (self.spec.parameters.len() < 8 && self.rng.random_bool(0.4)) {
            let hostile = self.spec.hostile;
            let name = self.fresh(&PARAMETER_NAMES, hostile);
            self.spec.parameters.push(name.clone());
            return name;
        }
        self.spec.parameters.choose(self.rng).cloned().unwrap_or_default()
    }

    /// A positive constant factor: parameters, their products and powers, numbers.
    fn coefficient(&mut self) -> String {
        match self.rng.random_range(0..7) {
            0 => self.parameter(),
            1 => format!("{} * {}", self.parameter(), self.parameter()),
            2 => format!("{}.powi(2)", self.parameter()),
            3 => format!("{} * {}", self.number(), self.parameter()),
            4 => format!("({} + {})", self.parameter(), self.parameter()),
            5 => format!("{} / {}", self.parameter(), self.parameter()),
            _ => self.parameter(),
        }
    }

    fn number(&mut self) -> String {
        ["2", "3", "0.5", "1.25", "0.055", "7", "1e-1", "10"].choose(self.rng).copied().unwrap_or("2").to_string()
    }

    /// Coordinates that terms may use freely (not the spinning or the solved one).
    fn free_coordinates(&self) -> Vec<usize> {
        (0..self.spec.coordinates.len())
            .filter(|&i| Some(i) != self.spec.spinning && Some(i) != self.spec.solved)
            .collect()
    }

    fn free_coordinate(&mut self) -> Option<String> {
        let free = self.free_coordinates();
        free.choose(self.rng).map(|&i| self.spec.coordinates[i].clone())
    }

    /// A linear combination of one or two free coordinates, vanishing at 0.
    fn linear(&mut self) -> Option<String> {
        let a = self.free_coordinate()?;
        let b = self.free_coordinate()?;
        Some(match self.rng.random_range(0..6) {
            0 | 1 => a,
            2 if a != b => format!("({a} - {b})"),
            3 if a != b => format!("({a} + 2 * {b})"),
            4 => format!("({a} / 2)"),
            _ => format!("(3 * {a})"),
        })
    }

    /// A function of the coordinates bounded below by a positive number (on the sampled box
    /// |q| ≤ 1): a mass-matrix entry's shape.
    fn positive_any(&mut self) -> String {
        let Some(a) = self.linear() else {
            return "1".into();
        };
        match self.rng.random_range(0..12) {
            0 => format!("(2 + cos({a}))"),
            1 => format!("(3 + sin({a}))"),
            2 => format!("(1 + {a}.powi(2))"),
            3 => format!("exp({a})"),
            4 => format!("sqrt(1 + {a}.powi(2))"),
            5 => format!("(1 + ln(1 + {a}.powi(2)))"),
            6 => format!("(2 + tan({a} / 4))"),
            7 => format!("(2 + {a}.cos())"),
            8 => format!("(1 / (2 + sin({a})))"),
            9 => format!("(1 + exp(-{a}.powi(2)))"),
            10 => format!("(2 - cos({a}) * sin({a}))"),
            _ => "1".into(),
        }
    }

    /// Any smooth function of the coordinates (the weights of a rank-one kinetic term).
    fn smooth_any(&mut self) -> String {
        let Some(a) = self.linear() else {
            return "1".into();
        };
        match self.rng.random_range(0..7) {
            0 => format!("cos({a})"),
            1 => format!("sin({a})"),
            2 => a,
            3 => format!("{} * cos({a})", self.parameter()),
            4 => format!("exp({a} / 2)"),
            5 => format!("{a}.sin()"),
            _ => "1".into(),
        }
    }

    /// A function of the coordinates with zero gradient at q = 0 (a potential term that keeps
    /// the origin an equilibrium).
    fn flat_at_zero_any(&mut self) -> String {
        let Some(a) = self.linear() else {
            return "0".into();
        };
        match self.rng.random_range(0..13) {
            0 | 1 => format!("{a}.powi(2) / 2"),
            2 => format!("{a}.powi(4)"),
            3 => format!("(1 - cos({a}))"),
            4 => format!("-cos({a})"),
            5 => format!("exp({a}.powi(2))"),
            6 => format!("sqrt(1 + {a}.powi(2))"),
            7 => format!("ln(1 + {a}.powi(2))"),
            8 => {
                let b = self.linear().unwrap_or_else(|| a.clone());
                format!("sin({a}) * sin({b})")
            }
            9 => {
                let b = self.linear().unwrap_or_else(|| a.clone());
                format!("{a} * tan({b})")
            }
            10 => {
                let b = self.linear().unwrap_or_else(|| a.clone());
                format!("{a}.powi(2) * cos({b})")
            }
            11 => {
                let b = self.linear().unwrap_or_else(|| a.clone());
                format!("{a}.powi(2) / (1 + {b}.powi(2))")
            }
            _ => format!("pow({a}, 2)"),
        }
    }

    /// Whether `text` uses only the functions of this model's palette.
    fn allowed(&self, text: &str) -> bool {
        FUNCTIONS.iter().all(|function| {
            self.palette.contains(function)
                || (!text.contains(&format!("{function}(")) && !text.contains(&format!(".{function}()")))
        })
    }

    /// A term from `make` within the palette (a few tries), else `fallback`.
    fn within_palette(&mut self, make: fn(&mut Self) -> String, fallback: &str) -> String {
        for _ in 0..20 {
            let text = make(self);
            if self.allowed(&text) {
                return text;
            }
        }
        fallback.replace("{a}", &self.linear().unwrap_or_else(|| "0".into()))
    }

    fn positive(&mut self) -> String {
        self.within_palette(Self::positive_any, "(1 + {a}.powi(2))")
    }

    fn smooth(&mut self) -> String {
        self.within_palette(Self::smooth_any, "{a}")
    }

    fn flat_at_zero(&mut self) -> String {
        self.within_palette(Self::flat_at_zero_any, "{a}.powi(2) / 2")
    }

    fn rate_squared(&mut self, coordinate: &str) -> String {
        match self.rng.random_range(0..5) {
            0 | 1 => format!("{coordinate}.dot().powi(2)"),
            2 => format!("{coordinate}.dot() * {coordinate}.dot()"),
            3 => format!("pow({coordinate}.dot(), 2)"),
            _ => format!("{coordinate}.dot().powf(2)"),
        }
    }

    /// A valid model.
    fn valid(&mut self) -> Spec {
        self.spec.hostile = self.rng.random_bool(0.08);
        if self.spec.hostile && self.rng.random_bool(0.3) {
            self.spec.name = HOSTILE_MODEL_NAMES.choose(self.rng).copied().unwrap_or("Model").to_string();
        }
        // Constrained models are larger: past `STRUCTURAL_ABOVE` (4) coordinates the derivation
        // keeps its results unexpanded, a path of its own.
        self.spec.constrained = self.rng.random_bool(0.2);
        let sizes: &[usize] = if self.spec.constrained { &[2, 3, 3, 4, 5, 5, 6] } else { &[1, 1, 2, 2, 2, 3, 3, 4] };
        let n = *sizes.choose(self.rng).unwrap_or(&2);
        for _ in 0..n {
            let hostile = self.spec.hostile;
            let name = self.fresh(&COORDINATE_NAMES, hostile);
            self.spec.coordinates.push(name);
        }
        if self.spec.hostile && self.rng.random_bool(0.5) {
            // A parameter named like the generated rate variable of a coordinate.
            let name = format!("{}_dot", self.spec.coordinates[0]);
            if !self.used.contains(&name) {
                self.used.push(name.clone());
                self.spec.parameters.push(name);
            }
        }
        let inputs = self.rng.random_range(0..=n.min(3));
        for _ in 0..inputs {
            let hostile = self.spec.hostile;
            let name = self.fresh(&INPUT_NAMES, hostile);
            self.spec.inputs.push(name);
        }
        let mode = self.rng.random_range(0..100);
        // Operating point: none (time may appear), a steady spin, a solved unknown, rest
        // written out, or rest by default (no section).
        let mut write_point = true;
        if mode < 12 {
            self.spec.operating_point = Some(vec!["none".into()]);
            self.spec.time_allowed = true;
            write_point = false;
        } else if mode < 22 && n >= 2 && !self.spec.constrained {
            self.spec.spinning = Some(n - 1);
        } else if mode < 30 && n >= 2 && !self.spec.constrained {
            self.spec.solved = Some(0);
        } else if mode < 36 {
            write_point = false;
        }
        self.definitions_and_energies();
        if self.spec.constrained {
            self.constraints();
        }
        if write_point {
            self.operating_point();
        }
        if self.rng.random_bool(0.08) && !self.spec.time_allowed && !self.spec.constrained {
            self.analysis_sections();
        }
        self.spec.shuffled = self.rng.random_bool(0.2);
        self.spec.clone()
    }

    fn definitions_and_energies(&mut self) {
        self.kinetic_terms();
        self.body_on_an_axis();
        self.potential_terms();
        self.dissipation_and_forces();
    }

    /// T: unused and chained definitions, a positive diagonal, rank-one couplings, a point on a
    /// pendulum and a rigid body by its angles.
    fn kinetic_terms(&mut self) {
        let n = self.spec.coordinates.len();
        // Unused and chained definitions.
        for _ in 0..self.rng.random_range(0..3) {
            let name = format!("unused{}", self.spec.lets.len());
            let value = format!("{} * {}", self.coefficient(), self.positive());
            self.spec.lets.push((name, value));
        }
        // A diagonal, positive term per coordinate: M = diag(positive) + positive semidefinite.
        for i in 0..n {
            let coordinate = self.spec.coordinates[i].clone();
            let coefficient = self.coefficient();
            let shape = if Some(i) == self.spec.spinning { "1".to_string() } else { self.positive() };
            let rate = self.rate_squared(&coordinate);
            if self.rng.random_bool(0.3) {
                let name = format!("hm{i}");
                self.spec.lets.push((name.clone(), format!("{coefficient} * {shape}")));
                if self.rng.random_bool(0.5) {
                    let chained = format!("hm{i}b");
                    self.spec.lets.push((chained.clone(), format!("{name} / 2")));
                    self.spec.kinetic.push(format!("{chained} * {rate}"));
                } else {
                    self.spec.kinetic.push(format!("{name} / 2 * {rate}"));
                }
            } else {
                self.spec.kinetic.push(format!("{coefficient} * {shape} / 2 * {rate}"));
            }
        }
        // Rank-one couplings ½ c (Σ w_i q̇_i)².
        let free = self.free_coordinates();
        for _ in 0..self.rng.random_range(0..3) {
            if free.is_empty() {
                break;
            }
            let count = self.rng.random_range(1..=free.len().min(3));
            let mut chosen: Vec<usize> = free.clone();
            chosen.shuffle(self.rng);
            chosen.truncate(count);
            let parts: Vec<String> =
                chosen.iter().map(|&i| format!("{} * {}.dot()", self.smooth(), self.spec.coordinates[i])).collect();
            let coefficient = self.coefficient();
            self.spec.kinetic.push(format!("{coefficient} / 2 * ({}).powi(2)", parts.join(" + ")));
        }
        // A point on a pendulum, by its velocity vector; its height in V.
        if self.rng.random_bool(0.3) {
            if let Some(coordinate) = self.free_coordinate() {
                let (mass, length, gravity) = (self.parameter(), self.parameter(), self.parameter());
                let k = self.spec.lets.len();
                self.spec.lets.push((
                    format!("pt{k}"),
                    format!("[{length} * sin({coordinate}), -{length} * cos({coordinate}), 0]"),
                ));
                self.spec.lets.push((format!("vel{k}"), format!("[{length} * cos({coordinate}) * {coordinate}.dot(), {length} * sin({coordinate}) * {coordinate}.dot(), 0]")));
                if let Some(other) =
                    self.free_coordinate().filter(|other| *other != coordinate && self.rng.random_bool(0.5))
                {
                    let second = self.parameter();
                    self.spec.lets.push((format!("vel2x{k}"), format!("vel{k} + [{second} * cos({other}) * {other}.dot(), {second} * sin({other}) * {other}.dot(), 0]")));
                    self.spec.kinetic.push(format!("{mass} / 2 * dot(vel2x{k}, vel2x{k})"));
                    self.spec.potential.push(format!("-{mass} * {gravity} * {second} * cos({other})"));
                } else {
                    self.spec.kinetic.push(format!("{mass} / 2 * dot(vel{k}, vel{k})"));
                }
                self.spec.potential.push(format!("{mass} * {gravity} * pt{k}[1]"));
            }
        }
        // A rigid body by body-fixed angles: rotational kinetic energy, gravity on its axis.
        let free = self.free_coordinates();
        if free.len() >= 3 && self.rng.random_bool(0.5) {
            let mut angles = free.clone();
            angles.shuffle(self.rng);
            let names: Vec<String> = angles[..3].iter().map(|&i| self.spec.coordinates[i].clone()).collect();
            // The two sequences with angle-rate functions, or any of the twelve with the angular
            // velocity of the matrix itself.
            let sequence = *["123", "321", "313", "132", "212", "231"].choose(self.rng).unwrap_or(&"123");
            let (i1, i2, i3) = (self.parameter(), self.parameter(), self.parameter());
            let k = self.spec.lets.len();
            let omega = if (sequence == "123" || sequence == "321") && self.rng.random_bool(0.5) {
                format!("angular_velocity_{sequence}({}, {}, {})", names[0], names[1], names[2])
            } else {
                format!("angular_velocity(rotation_{sequence}({}, {}, {}))", names[0], names[1], names[2])
            };
            self.spec.lets.push((format!("omega{k}"), omega));
            self.spec.lets.push((format!("inertia{k}"), format!("diag({i1}, {i2}, {i3})")));
            self.spec.kinetic.push(format!("dot(omega{k}, inertia{k} * omega{k}) / 2"));
            self.spec
                .lets
                .push((format!("rot{k}"), format!("rotation_{sequence}({}, {}, {})", names[0], names[1], names[2])));
            let diagonal = self.rng.random_range(0..3);
            match self.rng.random_range(0..4) {
                0 => {
                    let coefficient = self.coefficient();
                    self.spec.potential.push(format!("{coefficient} * (1 - rot{k}[{diagonal}][{diagonal}])"));
                }
                1 => {
                    let length = self.parameter();
                    self.spec.lets.push((format!("arm{k}"), format!("rot{k} * [0, 0, {length}]")));
                    let coefficient = self.coefficient();
                    self.spec.potential.push(format!("{coefficient} * arm{k}[2]"));
                    // The arm's tip as a point mass, its velocity the derivative of its position.
                    let mass = self.parameter();
                    self.spec.lets.push((format!("tip_velocity{k}"), format!("arm{k}.dot()")));
                    self.spec.kinetic.push(format!("{mass} / 2 * dot(tip_velocity{k}, tip_velocity{k})"));
                }
                2 => {
                    let length = self.parameter();
                    let mass = self.parameter();
                    self.spec.lets.push((format!("tip{k}"), format!("cross(omega{k}, [{length}, 0, 0])")));
                    self.spec.kinetic.push(format!("{mass} / 2 * dot(tip{k}, tip{k})"));
                }
                _ => {
                    self.spec.lets.push((format!("rtr{k}"), format!("transpose(rot{k}) * rot{k}")));
                    let coefficient = self.coefficient();
                    self.spec.potential.push(format!("{coefficient} * rtr{k}[1][1]"));
                    let (a, b, c) = (names[0].clone(), names[1].clone(), names[2].clone());
                    self.spec.lets.push((format!("small{k}"), format!("small_rotation({a}, {b}, {c})")));
                    let coefficient = self.coefficient();
                    self.spec
                        .potential
                        .push(format!("{coefficient} * dot(small{k} * [1, 0, 0], small{k} * [1, 0, 0])"));
                }
            }
        }
    }

    /// A rigid body turning about an axis of any length (`rotation_about`), its products of
    /// inertia included, by `body_kinetic` and `uniform_gravity_potential`. Its inertia
    /// `[[a + b, a − b, 0], [a − b, a + b, 0], [0, 0, c]]` has eigenvalues 2a, 2b and c, so T
    /// stays positive definite; hanging, it is at rest at the origin.
    fn body_on_an_axis(&mut self) {
        if !self.rng.random_bool(0.3) {
            return;
        }
        let Some(angle) = self.free_coordinate() else { return };
        let axis = [self.parameter(), self.parameter(), self.parameter()];
        let (a, b, c) = (self.parameter(), self.parameter(), self.parameter());
        let (mass, length, gravity) = (self.parameter(), self.parameter(), self.parameter());
        let k = self.spec.lets.len();
        self.spec
            .lets
            .push((format!("turn{k}"), format!("rotation_about([{}, {}, {}], {angle})", axis[0], axis[1], axis[2])));
        self.spec.lets.push((format!("centre{k}"), format!("turn{k} * [0, 0, -{length}]")));
        self.spec.kinetic.push(format!(
            "body_kinetic({mass}, [[{a} + {b}, {a} - {b}, 0], [{a} - {b}, {a} + {b}, 0], [0, 0, {c}]], centre{k}, turn{k})"
        ));
        self.spec.potential.push(format!("uniform_gravity_potential({mass}, [0, 0, -{gravity}], centre{k})"));
    }

    /// The steady spin, the solved coordinate, V's terms flat at the origin and a prescribed
    /// input in T.
    fn potential_terms(&mut self) {
        let n = self.spec.coordinates.len();
        // The steady spin: ½ I (ṡ + w(q) q̇_i)² and ½ c f(q) ṡ² with f flat at 0.
        if let Some(spinning) = self.spec.spinning {
            let s = self.spec.coordinates[spinning].clone();
            if let Some(other) = self.free_coordinate() {
                let weight = self.smooth();
                let coefficient = self.coefficient();
                self.spec.kinetic.push(format!("{coefficient} / 2 * ({s}.dot() + {weight} * {other}.dot()).powi(2)"));
            }
            if let Some(a) = self.linear() {
                let coefficient = self.coefficient();
                self.spec.kinetic.push(format!("{coefficient} * {a}.powi(2) * {s}.dot().powi(2) / 2"));
            }
        }
        // The solved coordinate: V = k/2 r² − F r, linear equation in r.
        if let Some(solved) = self.spec.solved {
            let r = self.spec.coordinates[solved].clone();
            let (stiffness, load) = (self.parameter(), self.parameter());
            self.spec.potential.push(format!("{stiffness} / 2 * {r}.powi(2)"));
            self.spec.potential.push(format!("-{load} * {r}"));
        }
        // V: terms flat at the origin.
        for _ in 0..self.rng.random_range(0..4) {
            let coefficient = self.coefficient();
            let shape = self.flat_at_zero();
            if self.rng.random_bool(0.2) {
                let name = format!("pe{}", self.spec.lets.len());
                self.spec.lets.push((name.clone(), format!("{coefficient} * {shape}")));
                self.spec.potential.push(name);
            } else {
                self.spec.potential.push(format!("{coefficient} * {shape}"));
            }
        }
        if self.spec.time_allowed && self.rng.random_bool(0.6) {
            // Explicit time: a modulated mass and stiffness, a moving support.
            let coordinate = self.spec.coordinates[0].clone();
            let (m, w, e) = (self.parameter(), self.parameter(), self.parameter());
            match self.rng.random_range(0..3) {
                0 => {
                    let rate = self.rate_squared(&coordinate);
                    self.spec.kinetic.push(format!("{m} * (2 + cos({w} * t)) / 2 * {rate}"));
                }
                1 => self.spec.potential.push(format!("{m} * (1 + {e} / 4 * cos({w} * t)) * {coordinate}.powi(2) / 2")),
                _ => self.spec.kinetic.push(format!("{m} / 2 * ({coordinate}.dot() + {e} * sin({w} * t)).powi(2)")),
            }
        }
        // A prescribed input (its rate given, zero where the input is) in T: M(q, u) then
        // depends on an input.
        // (Constrained models are linearised at run time, without prescribed inputs.)
        if !self.spec.inputs.is_empty() && !self.spec.constrained && self.rng.random_bool(0.12) {
            let input = self.spec.inputs[0].clone();
            let coordinate = self.spec.coordinates[self.rng.random_range(0..n)].clone();
            let (coefficient, gain) = (self.coefficient(), self.parameter());
            let rate = self.rate_squared(&coordinate);
            self.spec.kinetic.push(format!("{coefficient} * (2 + cos({input})) / 2 * {rate}"));
            self.spec.extra.push(format!("prescribed {{ {input}.dot() = -{gain} * {input} }}"));
        }
    }

    /// D, the forces and the outputs.
    fn dissipation_and_forces(&mut self) {
        // D: quadratic in the rates (never on the spinning coordinate).
        for _ in 0..self.rng.random_range(0..3) {
            let free = self.free_coordinates();
            let Some(&i) = free.choose(self.rng) else {
                break;
            };
            let coordinate = self.spec.coordinates[i].clone();
            let coefficient = self.coefficient();
            match self.rng.random_range(0..3) {
                0 => {
                    let rate = self.rate_squared(&coordinate);
                    self.spec.dissipation.push(format!("{coefficient} / 2 * {rate}"));
                }
                1 => {
                    let Some(&j) = free.choose(self.rng) else {
                        break;
                    };
                    let other = self.spec.coordinates[j].clone();
                    self.spec
                        .dissipation
                        .push(format!("{coefficient} / 2 * ({coordinate}.dot() - {other}.dot()).powi(2)"));
                }
                _ => {
                    let shape = self.positive();
                    self.spec.dissipation.push(format!("{coefficient} * {shape} / 2 * {coordinate}.dot().powi(2)"));
                }
            }
        }
        // Forces, zero at the operating point (inputs there are 0).
        let free = self.free_coordinates();
        for &i in &free {
            if !self.rng.random_bool(0.5) {
                continue;
            }
            let coordinate = self.spec.coordinates[i].clone();
            let input = self.spec.inputs.choose(self.rng).cloned();
            let force = match (self.rng.random_range(0..6), input) {
                (0 | 1, Some(input)) => input,
                (2, Some(input)) => format!("{} * {input} * cos({coordinate})", self.coefficient()),
                (3, Some(input)) if self.spec.inputs.len() > 1 => format!(
                    "{input} - {}",
                    self.spec.inputs.iter().find(|other| **other != input).cloned().unwrap_or_default()
                ),
                (4, _) => format!("-{} * {coordinate}.dot()", self.coefficient()),
                (5, _) => {
                    format!("{} * sin({})", self.coefficient(), self.linear().unwrap_or_else(|| coordinate.clone()))
                }
                (_, Some(input)) => format!("{input} * (1 + {coordinate}.powi(2))"),
                _ => continue,
            };
            let force = if self.spec.time_allowed && self.rng.random_bool(0.3) {
                format!("{force} + {} * cos(t)", self.parameter())
            } else {
                force
            };
            self.spec.forces.push((coordinate, force));
        }
        if self.spec.kinetic.is_empty() {
            self.spec.kinetic.push("0".into());
        }
        self.outputs();
    }

    /// Sometimes an `outputs` section: the forces written, and a coordinate's rate against a
    /// parameter (the oracle evaluates them from the IR).
    fn outputs(&mut self) {
        if !self.rng.random_bool(0.3) {
            return;
        }
        let mut outputs: Vec<String> =
            self.spec.forces.iter().enumerate().map(|(k, (_, force))| format!("force_{k} = {force}")).collect();
        if let Some(coordinate) = self.spec.coordinates.choose(self.rng).cloned() {
            outputs.push(format!("rate_{coordinate} = {} * {coordinate}.dot() - sin({coordinate})", self.parameter()));
        }
        self.spec.extra.push(format!("outputs {{ {} }}", outputs.join(", ")));
    }

    /// Constraints that hold at rest at the origin (the operating point, when there is one),
    /// each with a unit entry in a column of its own, so that the rows are independent and,
    /// with `M` positive definite, the saddle-point system is regular everywhere: holonomic
    /// `a − p g(b)`, rolling `ȧ − p w(q) ḃ`, and the no-slip condition of a sled or a knife
    /// edge written through velocity vectors, `dot(v + cross(ω, R r), R e₂)` (the rolling
    /// models users write). Their unit columns are never another constraint's other columns.
    fn constraints(&mut self) {
        let mut free = self.free_coordinates();
        free.shuffle(self.rng);
        let names: Vec<String> = free.iter().map(|&i| self.spec.coordinates[i].clone()).collect();
        let (mut holonomic, mut rolling) = (Vec::new(), Vec::new());
        let mut cursor = 0;
        let count = self.rng.random_range(1..=3);
        for k in 0..count {
            let remaining = names.len() - cursor;
            let vector = remaining >= 3 && self.rng.random_bool(0.45);
            if vector {
                // Coordinates x, y and a heading th of their own: the contact point at `arm`
                // ahead of the centre may not slip sideways.
                let (x, y, th) = (names[cursor].clone(), names[cursor + 1].clone(), names[cursor + 2].clone());
                cursor += 3;
                let arm = self.parameter();
                // A heading about z, written out: `rotation_321` and `rotation_123` take three
                // coordinates, not one angle and two zeros.
                let rotation = if self.rng.random_bool(0.5) {
                    format!("[[cos({th}), -sin({th}), 0], [sin({th}), cos({th}), 0], [0, 0, 1]]")
                } else {
                    format!("[[{th}.cos(), -{th}.sin(), 0], [{th}.sin(), {th}.cos(), 0], [0, 0, 1]]")
                };
                self.spec.lets.push((format!("heading{k}"), rotation));
                let centre = if self.rng.random_bool(0.5) {
                    format!("[{x}.dot(), {y}.dot(), 0]")
                } else {
                    // The same, as the derivative of the position.
                    format!("[{x}, {y}, 0].dot()")
                };
                self.spec.lets.push((format!("centre_velocity{k}"), centre));
                self.spec.lets.push((format!("spin{k}"), format!("[0, 0, {th}.dot()]")));
                self.spec.lets.push((
                    format!("contact_velocity{k}"),
                    format!("centre_velocity{k} + cross(spin{k}, heading{k} * [{arm}, 0, 0])"),
                ));
                rolling.push(format!("slip{k}: dot(contact_velocity{k}, heading{k} * [0, 1, 0])"));
                continue;
            }
            if remaining < 2 {
                break;
            }
            // The unit column `a`; `b` comes after every unit column, so no row's other entries
            // fall on another's unit column.
            let a = names[cursor].clone();
            let b = names[names.len() - 1].clone();
            cursor += 1;
            if cursor >= names.len() {
                break;
            }
            let p = self.parameter();
            if self.rng.random_bool(0.5) {
                let shape = match self.rng.random_range(0..4) {
                    0 => format!("sin({b})"),
                    1 => format!("{b}.powi(2)"),
                    2 => format!("(1 - cos({b}))"),
                    _ => format!("{b} * (2 + cos({b}))"),
                };
                let moving = if self.spec.time_allowed && self.rng.random_bool(0.4) {
                    format!(" - {} * sin(t) * {b}", self.parameter())
                } else {
                    String::new()
                };
                holonomic.push(format!("loop{k}: {a} - {p} * {shape}{moving}"));
            } else {
                let weight = self.smooth();
                let drift = if self.spec.time_allowed && self.rng.random_bool(0.4) {
                    format!(" - {} * cos(t)", self.parameter())
                } else {
                    String::new()
                };
                rolling.push(format!("grip{k}: {a}.dot() - {p} * {weight} * {b}.dot(){drift}"));
            }
        }
        if !holonomic.is_empty() {
            self.spec.extra.push(format!("constraints {{ {} }}", holonomic.join(", ")));
        }
        if !rolling.is_empty() {
            self.spec.extra.push(format!("rolling {{ {} }}", rolling.join(", ")));
        }
        self.spec.constrained = !holonomic.is_empty() || !rolling.is_empty();
    }

    fn operating_point(&mut self) {
        let mut entries = Vec::new();
        for i in 0..self.spec.coordinates.len() {
            let coordinate = self.spec.coordinates[i].clone();
            if Some(i) == self.spec.solved {
                entries.push(format!("{coordinate} = solve({coordinate}_eq)"));
                continue;
            }
            if self.rng.random_bool(0.5) {
                let zero = ["0", "0.0", "0 * pi", "-0"].choose(self.rng).copied().unwrap_or("0");
                let zero = if zero == "0 * pi" { format!("0 * {}", self.parameter()) } else { zero.to_string() };
                entries.push(format!("{coordinate} = {zero}"));
            }
            if Some(i) == self.spec.spinning {
                let rate = match self.rng.random_range(0..4) {
                    0 => self.parameter(),
                    1 => "2.5".into(),
                    2 => "2 * pi".into(),
                    _ => format!("sqrt({} / {})", self.parameter(), self.parameter()),
                };
                entries.push(format!("{coordinate}.dot() = {rate}"));
            } else if self.rng.random_bool(0.3) {
                entries.push(format!("{coordinate}.dot() = 0"));
            }
        }
        for input in self.spec.inputs.clone() {
            if self.rng.random_bool(0.3) {
                entries.push(format!("{input} = 0"));
            }
        }
        entries.shuffle(self.rng);
        self.spec.operating_point = Some(entries);
    }

    fn analysis_sections(&mut self) {
        self.spec.analysis = true;
        let first = self.spec.coordinates[0].clone();
        match self.rng.random_range(0..4) {
            0 => {
                let (a, b, c) = (self.parameter(), self.parameter(), self.parameter());
                self.spec.extra.push(format!("nondimensional {{ time = sqrt({a} / {b}) * t, energy = {c} }}"));
            }
            1 => {
                let last = self.spec.coordinates.last().cloned().unwrap_or_default();
                self.spec.extra.push(format!("coefficients {{ a1 = mass({first}, {first}), a2 = stiffness({first}, {last}) / mass({first}, {first}) }}"));
            }
            2 => {
                let (a, b, c) = (self.parameter(), self.parameter(), self.parameter());
                self.spec.extra.push(format!("nondimensional {{ time = sqrt({a} / {b}) * t, energy = {a} }}"));
                self.spec.extra.push(format!("groups {{ g1 = {b} / {a}, g2 = {c} }}"));
            }
            _ => {
                let epsilon = self.fresh(&["eps", "epsilon", "small"], false);
                self.spec.parameters.push(epsilon.clone());
                let coefficient = self.coefficient();
                self.spec.potential.push(format!("{epsilon} * {coefficient} * {first}.powi(2)"));
                self.spec.extra.push(format!("small_parameter = {epsilon};"));
            }
        }
    }

    /// One near-valid mutation of a valid model, with what the toolkit must then do.
    fn mutate(&mut self, spec: &mut Spec) -> (String, Expect) {
        let first = spec.coordinates[0].clone();
        let parameter = spec.parameters.first().cloned().unwrap_or_else(|| "m".into());
        let with_operating_point =
            spec.operating_point.as_ref().is_some_and(|entries| entries.first().map(String::as_str) != Some("none"));
        let choice = self.rng.random_range(0..33);
        match choice {
            0..=16 => self.mutate_names_and_values(spec, choice, &first, &parameter),
            17..=24 => self.mutate_sections(spec, choice, &first, &parameter, with_operating_point),
            _ => self.mutate_other_sections(spec, choice, &first, &parameter),
        }
    }

    /// Mutations 0–16 of [`Generator::mutate`]: names, values and expressions.
    fn mutate_names_and_values(
        &mut self,
        spec: &mut Spec,
        choice: usize,
        first: &str,
        parameter: &str,
    ) -> (String, Expect) {
        match choice {
            0 => {
                // A typo'd name in T.
                let names: Vec<String> = spec.coordinates.iter().chain(&spec.parameters).cloned().collect();
                for term in spec.kinetic.iter_mut() {
                    for name in &names {
                        if let Some(replaced) = replace_word(term, name, &format!("{name}x")) {
                            *term = replaced;
                            return ("typo".into(), Expect::LanguageError);
                        }
                    }
                }
                spec.kinetic.push(format!("{parameter}x * {first}.dot().powi(2)"));
                ("typo".into(), Expect::LanguageError)
            }
            1 => {
                let function = ["cosh", "abs", "sinh", "atan", "log", "exp2", "signum", "atan2", "max"]
                    .choose(self.rng)
                    .copied()
                    .unwrap_or("cosh");
                spec.potential.push(format!("{parameter} * {function}({first})"));
                (format!("unknown function {function}"), Expect::LanguageError)
            }
            2 => {
                spec.potential.push(format!("{parameter} * {first}^2"));
                ("x^2".into(), Expect::LanguageError)
            }
            3 => {
                spec.kinetic.push(format!("{parameter} * {first}.ddot()"));
                ("acceleration .ddot()".into(), Expect::LanguageError)
            }
            4 => {
                spec.potential.push(format!("{parameter} * {first}.dot().powi(2)"));
                ("rate in V".into(), Expect::LanguageError)
            }
            5 => {
                if spec.inputs.is_empty() {
                    spec.inputs.push("u_extra".into());
                }
                spec.kinetic.push(format!("{parameter} * {} * {first}.dot().powi(2)", spec.inputs[0]));
                // A prescribed input may stand in T.
                let prescribed = spec.extra.iter().any(|section| section.starts_with("prescribed"));
                ("input in T".into(), if prescribed { Expect::Any } else { Expect::LanguageError })
            }
            6 => {
                let depth = *[50, 200, 1000, 5000].choose(self.rng).unwrap_or(&200);
                spec.potential.push(format!("{parameter} * {}{first}{}.powi(2)", "(".repeat(depth), ")".repeat(depth)));
                (format!("{depth} nested parentheses"), Expect::Any)
            }
            7 => {
                let count = *[100, 101, 1000].choose(self.rng).unwrap_or(&100);
                spec.potential.push(format!("{parameter} * {}{first}.powi(2)", "-".repeat(count)));
                (format!("{count} `-` in a row"), Expect::Any)
            }
            8 => {
                let depth = *[30, 200, 1000].choose(self.rng).unwrap_or(&200);
                let function = ["sin", "cos", "exp", "sqrt", "tan"].choose(self.rng).copied().unwrap_or("sin");
                spec.potential.push(format!(
                    "{parameter} * {}{first}{}.powi(2)",
                    format!("{function}(").repeat(depth),
                    ")".repeat(depth)
                ));
                (format!("{depth} nested {function}"), Expect::Any)
            }
            9 => {
                let depth = *[100, 500].choose(self.rng).unwrap_or(&100);
                let mut nested = first.to_string();
                for i in 0..depth {
                    nested =
                        if i % 2 == 0 { format!("({first} + {nested})") } else { format!("({nested} * {parameter})") };
                }
                spec.potential.push(format!("{parameter} * {nested}.powi(2)"));
                (format!("{depth} nested sums and products"), Expect::Any)
            }
            10 => {
                let count = *[1000, 3000].choose(self.rng).unwrap_or(&1000);
                let terms: Vec<String> = (1..=count).map(|i| format!("{parameter} * {first}.powi(2) / {i}")).collect();
                spec.potential.push(format!("({})", terms.join(" + ")));
                (format!("a sum of {count} terms"), Expect::Success)
            }
            11 => {
                let count = *[200, 600].choose(self.rng).unwrap_or(&200);
                let terms: Vec<String> = (1..=count).map(|i| format!("{first}.powi({}) / {i}", 2 * i)).collect();
                spec.potential.push(format!("{parameter} * ({})", terms.join(" + ")));
                // A solved unknown must enter its equation linearly, and this one no longer does.
                let expect = if spec.solved == Some(0) { Expect::Error } else { Expect::Success };
                (format!("a polynomial of degree {}", 2 * count), expect)
            }
            12 => {
                let exponent = ["3000000000", "2147483648", "-3", "100000", "0.5", "-0.5"]
                    .choose(self.rng)
                    .copied()
                    .unwrap_or("3000000000");
                let method = if exponent.contains('.') { "powf" } else { "powi" };
                spec.potential.push(format!("{parameter} * {first}.{method}({exponent})"));
                (format!("exponent {exponent}"), Expect::Any)
            }
            13 => {
                let zero = ["0".to_string(), "0.0".to_string(), format!("({parameter} - {parameter})")]
                    .choose(self.rng)
                    .cloned()
                    .unwrap_or_default();
                spec.potential.push(format!("{parameter} / {zero} * {first}.powi(2)"));
                (format!("division by {zero}"), Expect::Error)
            }
            14 => {
                let term = ["sqrt(-1)", "ln(-1)", "ln(0)", "pow(-1, 0.5)", "(-8).powf(1 / 3)", "sqrt(-4)"]
                    .choose(self.rng)
                    .copied()
                    .unwrap_or("sqrt(-1)");
                spec.potential.push(format!("{parameter} * {term} * {first}.powi(2)"));
                (term.to_string(), Expect::Error)
            }
            15 => {
                let term = [
                    "exp(1000)",
                    "exp(exp(exp({q})))",
                    "exp(710) * {q}.powi(2)",
                    "exp(-1000) * {q}.powi(2)",
                    "exp({q}.powi(2)) * 1e30",
                ]
                .choose(self.rng)
                .copied()
                .unwrap_or("exp(1000)");
                let term = term.replace("{q}", first);
                spec.potential.push(format!("{parameter} * {term}"));
                (term.to_string(), Expect::Any)
            }
            // 16.
            _ => {
                let raw = ["r#t", "r#pi", "r#sin", "r#type", "r#struct", "r#fn", "r#self_", "r#m"]
                    .choose(self.rng)
                    .copied()
                    .unwrap_or("r#t");
                if !spec.coordinates.contains(&raw.to_string()) && !spec.parameters.contains(&raw.to_string()) {
                    rename_everywhere(spec, first, raw);
                }
                (format!("`{raw}` as a coordinate name"), Expect::Any)
            }
        }
    }

    /// Mutations 17–24 of [`Generator::mutate`]: time, and the operating point.
    fn mutate_sections(
        &mut self,
        spec: &mut Spec,
        choice: usize,
        first: &str,
        parameter: &str,
        with_operating_point: bool,
    ) -> (String, Expect) {
        match choice {
            17 if with_operating_point && spec.solved != Some(0) && spec.spinning != Some(0) => {
                spec.potential.push(format!("{parameter} * (1 - cos({first}))"));
                set_entry(spec, first, &format!("{first} = 1 / 2"));
                ("not an equilibrium".into(), Expect::Error)
            }
            18 if with_operating_point => {
                let (k, e, w) = (parameter, spec.parameters.last().cloned().unwrap_or_default(), "w_t".to_string());
                spec.parameters.push(w.clone());
                spec.potential.push(format!("{k} * (1 + {e} * cos({w} * t)) * {first}.powi(2) / 2"));
                ("time-dependent stiffness (periodic linearisation)".into(), Expect::Error)
            }
            19 if with_operating_point => {
                spec.kinetic.push(format!("{parameter} * (2 + cos(t)) / 2 * {first}.dot().powi(2)"));
                ("time in T with an operating point".into(), Expect::Error)
            }
            20 => {
                let mut entries = vec![format!("{first} = t"), format!("{first}.dot() = 2 * t")];
                if let Some(input) = spec.inputs.first() {
                    entries.push(format!("{first} = {input}"));
                    entries.push(format!("{first}.dot() = {input}"));
                }
                if let Some(second) = spec.coordinates.get(1) {
                    entries.push(format!("{second} = {first}"));
                }
                let entry = entries.choose(self.rng).cloned().unwrap_or_default();
                let target = entry.split([' ', '.']).next().unwrap_or_default().to_string();
                set_entry(spec, &target, &entry);
                (format!("operating point `{entry}`"), Expect::LanguageError)
            }
            21 => {
                spec.kinetic.push(format!("{parameter} * {first}.dot().powi(4)"));
                ("T quartic in the rates".into(), Expect::Error)
            }
            22 => {
                // An earlier mutation's input or acceleration in T stays (its language error must
                // still come).
                let inputs: Vec<String> =
                    spec.kinetic.iter().filter(|term| keeps_language_error(spec, term)).cloned().collect();
                spec.kinetic = vec![format!("-{parameter} / 2 * {first}.dot().powi(2)")];
                spec.kinetic.extend(inputs);
                spec.kinetic.extend(
                    spec.coordinates[1..]
                        .iter()
                        .map(|coordinate| format!("{parameter} / 2 * {coordinate}.dot().powi(2)")),
                );
                ("indefinite T".into(), Expect::Error)
            }
            23 => {
                let rates: Vec<String> =
                    spec.coordinates.iter().map(|coordinate| format!("{coordinate}.dot()")).collect();
                let inputs: Vec<String> =
                    spec.kinetic.iter().filter(|term| keeps_language_error(spec, term)).cloned().collect();
                spec.kinetic = vec![format!("{parameter} / 2 * ({}).powi(2)", rates.join(" + "))];
                if spec.coordinates.len() == 1 {
                    spec.kinetic = vec!["0 * m".replace('m', parameter)];
                }
                spec.kinetic.extend(inputs);
                ("singular T".into(), Expect::Error)
            }
            24 => {
                let (label, text) = *[
                    ("duplicate kinetic", "kinetic = 1;"),
                    ("unknown section", "kinetc = 1;"),
                    ("empty coordinates", "coordinates { }"),
                    ("a literal past the exact reader's bounds", "let big = 1e2000;"),
                    ("a typed literal", "let typed = 2f64;"),
                    ("a string literal", "let text = \"m\";"),
                    ("an out-of-range index", "let bad = [1, 2, 3][3];"),
                    ("a vector as a scalar", "potential = [1, 2, 3];"),
                    ("dot with one argument", "let bad = dot([1, 2, 3]);"),
                    ("`pi.dot()`", "let bad = pi.dot();"),
                    ("`t.dot()`", "let bad = t.dot();"),
                    ("`sin.dot()`", "let bad = sin.dot();"),
                    ("a definition used before it is defined", "let early = later; let later = 1;"),
                    ("a closure", "let bad = |x| x;"),
                    ("a duplicate name", "let unused0 = 1; let unused0 = 2;"),
                    ("a comparison", "let bad = 1 < 2;"),
                ]
                .choose(self.rng)
                .unwrap_or(&("duplicate kinetic", "kinetic = 1;"));
                spec.extra.push(text.to_string());
                (label.to_string(), Expect::LanguageError)
            }
            _ => self.long_let_chain(spec, first, parameter),
        }
    }

    /// Mutations 25–32 of [`Generator::mutate`]: the other sections.
    fn mutate_other_sections(
        &mut self,
        spec: &mut Spec,
        choice: usize,
        first: &str,
        parameter: &str,
    ) -> (String, Expect) {
        match choice {
            25 => {
                spec.forces.push(("nonexistent".into(), parameter.to_string()));
                ("a force on a non-coordinate".into(), Expect::LanguageError)
            }
            26 => {
                let value = format!("{}", self.rng.random_range(-300..300) as f64 / 100.0);
                let entry = format!("{first} = {value}");
                set_entry(spec, first, &entry);
                (format!("operating point at {value}"), Expect::Any)
            }
            27 => {
                let mut coefficient = String::from("1");
                for _ in 0..self.rng.random_range(20..40) {
                    coefficient.push('0');
                }
                spec.potential.push(format!("{coefficient} * {first}.powi(2)"));
                (format!("a {}-digit literal", coefficient.len()), Expect::Any)
            }
            29..=30 => {
                // Constraints, holonomic or rolling, from the model's own terms: often valid,
                // sometimes violated at the operating point, redundant, or not linear in the
                // rates.
                let last = spec.coordinates.last().cloned().unwrap_or_else(|| first.to_string());
                let holonomic = [
                    format!("{first}.powi(2) + {last}.powi(2) - {parameter}.powi(2)"),
                    format!("{first} - {parameter} * sin({last})"),
                    format!("{first} - {last}"),
                    format!("{first} * {parameter} - cos({last} + t)"),
                    spec.potential.first().cloned().unwrap_or_else(|| format!("{first} - 1")),
                ];
                let rolling = [
                    format!("{first}.dot() - {parameter} * cos({last}) * {last}.dot()"),
                    format!("{first}.dot() + {last}.dot() - {parameter}"),
                    format!("sin({first}.dot()) - {last}.dot()"),
                    format!("{first}.dot().powi(2) - {last}.dot()"),
                    format!("{parameter} * {first}"),
                ];
                let section = if choice == 29 {
                    let count = self.rng.random_range(1..=2);
                    let entries: Vec<String> = (0..count)
                        .map(|k| format!("c{k}: {}", holonomic.choose(self.rng).cloned().unwrap_or_default()))
                        .collect();
                    format!("constraints {{ {} }}", entries.join(", "))
                } else {
                    format!("rolling {{ r0: {} }}", rolling.choose(self.rng).cloned().unwrap_or_default())
                };
                if self.rng.random_bool(0.7) {
                    // The sections a constrained model cannot have.
                    spec.extra.retain(|section| {
                        !section.starts_with("nondimensional")
                            && !section.starts_with("groups")
                            && !section.starts_with("coefficients")
                            && !section.starts_with("small_parameter")
                    });
                    spec.analysis = false;
                    spec.solved = None;
                }
                spec.extra.push(section.clone());
                (format!("constrained: {section}"), Expect::Any)
            }
            31 => {
                // A declared period: periodic coefficients for a Floquet analysis (with time in
                // the potential), or a period that is not a constant.
                let period = [
                    "period = 2 * pi;".to_string(),
                    format!("period = {parameter};"),
                    format!("period = {first};"),
                    "period = 0;".to_string(),
                ]
                .choose(self.rng)
                .cloned()
                .unwrap_or_default();
                spec.potential.push(format!("{parameter} * (1 + cos(2 * t)) * {first}.powi(2) / 2"));
                spec.extra.push(period.clone());
                let expect = if period == "period = 0;" { Expect::LanguageError } else { Expect::Any };
                (format!("periodic: {period}"), expect)
            }
            28 => {
                spec.operating_point = Some(vec!["none".into()]);
                // The sections that analyse a linearisation have no effect without one, and
                // are errors there.
                spec.extra.retain(|section| {
                    !section.starts_with("nondimensional")
                        && !section.starts_with("groups")
                        && !section.starts_with("coefficients")
                        && !section.starts_with("small_parameter")
                        && !section.starts_with("period")
                });
                spec.analysis = false;
                spec.potential.push(format!("{parameter} * (1 + cos(3 * t)) * {first}.powi(2)"));
                ("no operating point, time in V".into(), Expect::Success)
            }
            _ => self.long_let_chain(spec, first, parameter),
        }
    }

    /// The fallback mutation: a long chain of definitions, each using the previous one twice.
    fn long_let_chain(&mut self, spec: &mut Spec, first: &str, parameter: &str) -> (String, Expect) {
        spec.lets.push(("deep".into(), first.to_string()));
        for i in 0..self.rng.random_range(50..400) {
            let previous = if i == 0 { "deep".to_string() } else { format!("deep{}", i - 1) };
            spec.lets.push((format!("deep{i}"), format!("{previous} * {previous} / 2 + {first}")));
        }
        let last = spec.lets.last().map(|(name, _)| name.clone()).unwrap_or_default();
        spec.dissipation.push(format!("{parameter} * 0 * {last}"));
        ("a long let chain (exponential if expanded)".into(), Expect::Any)
    }
}

/// Whether a term of T carries an earlier mutation's language error (an input without a
/// declared rate, or an acceleration), which a later rewrite of T must keep. A prescribed
/// input is no error in T: kept, its term would change the rewritten T.
fn keeps_language_error(spec: &Spec, term: &str) -> bool {
    let prescribed = |input: &String| {
        spec.extra
            .iter()
            .any(|section| section.starts_with("prescribed") && replace_word(section, input, "_").is_some())
    };
    spec.inputs.iter().filter(|input| !prescribed(input)).any(|input| replace_word(term, input, "_").is_some())
        || term.contains(".ddot()")
}

/// Replaces the first whole-word occurrence of `name` in `text`.
fn replace_word(text: &str, name: &str, replacement: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let is_word = |byte: u8| byte.is_ascii_alphanumeric() || byte == b'_' || byte == b'#';
    let mut start = 0;
    while let Some(found) = text[start..].find(name) {
        let at = start + found;
        let end = at + name.len();
        let before_ok = at == 0 || !is_word(bytes[at - 1]);
        let after_ok = end == bytes.len() || !is_word(bytes[end]);
        if before_ok && after_ok {
            return Some(format!("{}{replacement}{}", &text[..at], &text[end..]));
        }
        start = end;
    }
    None
}

fn replace_all_words(text: &str, name: &str, replacement: &str) -> String {
    let mut out = text.to_string();
    let mut guard = 0;
    while let Some(replaced) = replace_word(&out, name, replacement) {
        out = replaced;
        guard += 1;
        if guard > 10_000 {
            break;
        }
    }
    out
}

fn rename_everywhere(spec: &mut Spec, from: &str, to: &str) {
    let rename = |text: &mut String| *text = replace_all_words(text, from, to);
    spec.coordinates.iter_mut().for_each(&rename);
    spec.lets.iter_mut().for_each(|(_, value)| rename(value));
    spec.kinetic.iter_mut().chain(spec.potential.iter_mut()).chain(spec.dissipation.iter_mut()).for_each(&rename);
    spec.forces.iter_mut().for_each(|(coordinate, force)| {
        rename(coordinate);
        rename(force);
    });
    if let Some(entries) = &mut spec.operating_point {
        entries.iter_mut().for_each(&rename);
    }
    spec.extra.iter_mut().for_each(rename);
}

/// Sets an operating-point entry, replacing the coordinate's value entry if there is one.
fn set_entry(spec: &mut Spec, coordinate: &str, entry: &str) {
    let entries = spec.operating_point.get_or_insert_with(Vec::new);
    if entries.first().map(String::as_str) == Some("none") {
        entries.clear();
    }
    let prefix = format!("{coordinate} =");
    entries.retain(|existing| !existing.starts_with(&prefix));
    entries.push(entry.to_string());
}

/// A lexical token of a model's text: its byte range.
#[derive(Clone, Copy)]
struct Token {
    start: usize,
    end: usize,
    kind: TokenKind,
}

#[derive(Clone, Copy, PartialEq)]
enum TokenKind {
    Identifier,
    Number,
    Punctuation,
}

/// The tokens of `text`, skipping whitespace, comments and string literals.
fn tokens(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let byte = bytes[at];
        if byte.is_ascii_whitespace() {
            at += 1;
        } else if text[at..].starts_with("//") {
            at = text[at..].find('\n').map_or(bytes.len(), |end| at + end);
        } else if byte == b'"' {
            at += 1;
            while at < bytes.len() && bytes[at] != b'"' {
                at += if bytes[at] == b'\\' { 2 } else { 1 };
            }
            at += 1;
        } else if byte.is_ascii_alphabetic() || byte == b'_' {
            let start = at;
            while at < bytes.len() && (bytes[at].is_ascii_alphanumeric() || bytes[at] == b'_') {
                at += 1;
            }
            out.push(Token { start, end: at, kind: TokenKind::Identifier });
        } else if byte.is_ascii_digit() {
            let start = at;
            while at < bytes.len()
                && (bytes[at].is_ascii_alphanumeric()
                    || bytes[at] == b'_'
                    || (bytes[at] == b'.' && bytes.get(at + 1).is_some_and(u8::is_ascii_digit)))
            {
                at += 1;
            }
            out.push(Token { start, end: at, kind: TokenKind::Number });
        } else {
            let width = text[at..].chars().next().map_or(1, char::len_utf8);
            out.push(Token { start: at, end: at + width, kind: TokenKind::Punctuation });
            at += width;
        }
    }
    out
}

const KEYWORDS: [&str; 6] = ["model", "pub", "struct", "let", "lagrange_runtime", "doc"];

/// One random textual mutation of a model's text; returns its label.
fn mutate_text(rng: &mut StdRng, text: &mut String) -> String {
    let all = tokens(text);
    // Leave `model! {` and the struct line alone (the first few tokens).
    let body: Vec<Token> = all.iter().copied().skip(8).collect();
    if body.is_empty() {
        return "nothing to mutate".into();
    }
    let operators: Vec<Token> = body
        .iter()
        .copied()
        .filter(|token| {
            token.kind == TokenKind::Punctuation && matches!(&text[token.start..token.end], "+" | "-" | "*" | "/")
        })
        .collect();
    let identifiers: Vec<Token> = body
        .iter()
        .copied()
        .filter(|token| token.kind == TokenKind::Identifier && !KEYWORDS.contains(&&text[token.start..token.end]))
        .collect();
    let numbers: Vec<Token> = body.iter().copied().filter(|token| token.kind == TokenKind::Number).collect();
    for _ in 0..10 {
        match rng.random_range(0..7) {
            0 => {
                let Some(token) = body.choose(rng) else {
                    continue;
                };
                let removed = text[token.start..token.end].to_string();
                text.replace_range(token.start..token.end, "");
                return format!("delete token `{removed}`");
            }
            1 => {
                // Duplicate the term after a `+` or `-`.
                let plus: Vec<usize> = body
                    .iter()
                    .enumerate()
                    .filter(|(_, token)| matches!(&text[token.start..token.end], "+" | "-"))
                    .map(|(i, _)| i)
                    .collect();
                let Some(&at) = plus.choose(rng) else {
                    continue;
                };
                let mut depth = 0i32;
                let mut end = at + 1;
                while end < body.len() {
                    let piece = &text[body[end].start..body[end].end];
                    match piece {
                        "(" | "[" | "{" => depth += 1,
                        ")" | "]" | "}" if depth == 0 => break,
                        ")" | "]" | "}" => depth -= 1,
                        "+" | "-" | ";" | "," if depth == 0 => break,
                        _ => {}
                    }
                    end += 1;
                }
                if end <= at + 1 || end >= body.len() {
                    continue;
                }
                let term = text[body[at].start..body[end - 1].end].to_string();
                text.insert_str(body[end - 1].end, &format!(" {term}"));
                return format!("duplicate term `{}`", shorten(&term));
            }
            2 => {
                let Some(token) = operators.choose(rng) else {
                    continue;
                };
                let old = text[token.start..token.end].to_string();
                let new = ["+", "-", "*", "/"]
                    .iter()
                    .filter(|op| **op != old)
                    .copied()
                    .collect::<Vec<_>>()
                    .choose(rng)
                    .copied()
                    .unwrap_or("+");
                text.replace_range(token.start..token.end, new);
                return format!("swap `{old}` for `{new}`");
            }
            3 => {
                let Some(token) = identifiers.choose(rng) else {
                    continue;
                };
                let old = text[token.start..token.end].to_string();
                let new = if rng.random_bool(0.5) {
                    format!("{old}_x")
                } else {
                    identifiers
                        .choose(rng)
                        .map(|other| text[other.start..other.end].to_string())
                        .unwrap_or_else(|| format!("{old}2"))
                };
                text.replace_range(token.start..token.end, &new);
                return format!("rename `{old}` to `{new}`");
            }
            4 => {
                let Some(token) = numbers.choose(rng) else {
                    continue;
                };
                let old = text[token.start..token.end].to_string();
                // SI constants beside the extremes: exact numbers past 128 bits (m_e is 91093837015/10⁴¹).
                let new = [
                    "0",
                    "1e40",
                    "3000000000",
                    "0.5",
                    "1",
                    "100000000000000000000",
                    "9.1093837015e-31",
                    "6.02214076e23",
                ]
                .choose(rng)
                .copied()
                .unwrap_or("0");
                text.replace_range(token.start..token.end, new);
                return format!("number `{old}` to `{new}`");
            }
            5 => {
                let Some(token) = identifiers.choose(rng) else {
                    continue;
                };
                let name = text[token.start..token.end].to_string();
                text.insert_str(token.end, ".dot()");
                return format!("`{name}` to `{name}.dot()`");
            }
            _ => {
                // Wrap a random token in `sin(…)`.
                let Some(token) = identifiers.iter().chain(&numbers).collect::<Vec<_>>().choose(rng).copied().copied()
                else {
                    continue;
                };
                let name = text[token.start..token.end].to_string();
                text.insert(token.end, ')');
                text.insert_str(token.start, "sin(");
                return format!("`{name}` to `sin({name})`");
            }
        }
    }
    "nothing mutated".into()
}

fn shorten(text: &str) -> String {
    let flat: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if flat.chars().count() > 40 {
        format!("{}…", flat.chars().take(40).collect::<String>())
    } else {
        flat
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_are_deterministic_and_parse_as_files() {
        // Long sums nest deeply in syn's tree: parse on a stack like the fuzz child's.
        std::thread::Builder::new()
            .stack_size(crate::fuzz::child::STACK_BYTES)
            .spawn(valid_cases_parse)
            .unwrap()
            .join()
            .unwrap();
    }

    fn valid_cases_parse() {
        // Every kind of term is reached: the body on an axis of any length among them.
        let mut bodies_on_an_axis = 0;
        for index in 0..200 {
            let a = case(7, index, &[]);
            bodies_on_an_axis +=
                usize::from(a.source.contains("rotation_about(") && a.source.contains("body_kinetic("));
            let b = case(7, index, &[]);
            assert_eq!(a.source, b.source);
            if a.expect == Expect::Success {
                let invocations = lagrange_syntax::models_in_source(&a.source)
                    .unwrap_or_else(|error| panic!("case {index}: {error}\n{}", a.source));
                assert_eq!(invocations.len(), 1);
                if let Err(error) = &invocations[0].models {
                    panic!("valid case {index} ({}) rejected: {error}\n{}", a.kind, a.source);
                }
            }
        }
        assert!(bodies_on_an_axis > 0, "no case has a body on an axis");
    }

    #[test]
    fn replace_word_respects_word_boundaries() {
        assert_eq!(replace_word("q1 + q10 * q1", "q1", "z").as_deref(), Some("z + q10 * q1"));
        assert_eq!(replace_all_words("q1 + q10 * q1.dot()", "q1", "r#t"), "r#t + q10 * r#t.dot()");
    }
}
