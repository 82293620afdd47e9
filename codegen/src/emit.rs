//! Emission of a model's generated Rust file from its equations: common subexpressions shared
//! through a hash-consed DAG, text formatted by prettyplease, a header with the fingerprint.

use crate::{Equations, Linear, LinearAnalysis};
use lagrange_syntax::layout::{fingerprint_line, GENERATED_HEADER};
use lagrange_syntax::{fingerprint, Expr, Model, Rational, StateEntry, Symbol};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write;


/// Operation counts of the emitted code, before and after sharing common subexpressions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OperationCount {
    /// Arithmetic operations and function calls in the expression trees.
    pub before_cse: usize,
    /// The same, counting each shared subexpression once per function.
    pub after_cse: usize,
}

impl std::ops::AddAssign for OperationCount {
    fn add_assign(&mut self, other: OperationCount) {
        self.before_cse += other.before_cse;
        self.after_cse += other.after_cse;
    }
}

/// The generated file's text and its operation counts.
#[derive(Clone, Debug)]
pub struct Emitted {
    /// The whole file, header included.
    pub text: String,
    /// Operation counts over all emitted functions.
    pub operations: OperationCount,
    /// Operation counts of `mass_matrix_and_forcing` alone: `(M, f)`, what a right-hand side
    /// evaluates.
    pub mass_and_forcing: OperationCount,
}

type NodeId = usize;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Node {
    Number(Rational),
    Symbol(Symbol),
    Add(Vec<NodeId>),
    Mul(Vec<NodeId>),
    Pow(NodeId, NodeId),
    Call(lagrange_syntax::Function, NodeId),
}

/// A hash-consed expression DAG: equal subexpressions get one id, and ids are topologically
/// ordered (children before parents).
#[derive(Default)]
struct Dag {
    nodes: Vec<Node>,
    ids: HashMap<Node, NodeId>,
}

impl Dag {
    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(id) = self.ids.get(&node) {
            return *id;
        }
        self.nodes.push(node.clone());
        self.ids.insert(node, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    fn insert(&mut self, expr: &Expr) -> NodeId {
        let node = match expr {
            Expr::Number(value) => Node::Number(*value),
            Expr::Symbol(symbol) => Node::Symbol(*symbol),
            Expr::Add(terms) => Node::Add(terms.iter().map(|term| self.insert(term)).collect()),
            Expr::Mul(factors) => Node::Mul(factors.iter().map(|factor| self.insert(factor)).collect()),
            Expr::Pow(base, exponent) => Node::Pow(self.insert(base), self.insert(exponent)),
            Expr::Call(function, argument) => Node::Call(*function, self.insert(argument)),
        };
        self.intern(node)
    }

    fn children(&self, id: NodeId) -> Vec<NodeId> {
        match &self.nodes[id] {
            Node::Number(_) | Node::Symbol(_) => Vec::new(),
            Node::Add(items) | Node::Mul(items) => items.clone(),
            Node::Pow(base, exponent) => vec![*base, *exponent],
            Node::Call(_, argument) => vec![*argument],
        }
    }

    fn own_operations(&self, id: NodeId) -> usize {
        match &self.nodes[id] {
            Node::Number(_) | Node::Symbol(_) => 0,
            Node::Add(items) | Node::Mul(items) => items.len().saturating_sub(1),
            Node::Pow(..) | Node::Call(..) => 1,
        }
    }
}

fn tree_operations(expr: &Expr) -> usize {
    match expr {
        Expr::Number(_) | Expr::Symbol(_) => 0,
        Expr::Add(items) | Expr::Mul(items) => items.len().saturating_sub(1) + items.iter().map(tree_operations).sum::<usize>(),
        Expr::Pow(base, exponent) => 1 + tree_operations(base) + tree_operations(exponent),
        Expr::Call(_, argument) => 1 + tree_operations(argument),
    }
}

/// Rust identifiers for a model's symbols inside generated functions, unique among themselves
/// and against the functions' own names.
struct Names {
    /// The generated type and the state and input sizes, for split bodies' part functions.
    type_name: String,
    coordinates: usize,
    inputs: usize,
    symbols: BTreeMap<Symbol, String>,
    fields: Vec<String>,
    taken: BTreeSet<String>,
}

impl Names {
    fn new(model: &Model) -> Names {
        let mut names = Names { type_name: model.name.clone(), coordinates: model.coordinates.len(), inputs: model.inputs.len(), symbols: BTreeMap::new(), fields: model.parameters.iter().map(|parameter| parameter.name.clone()).collect(), taken: ["t", "q", "q_dot", "u", "self", "mass_matrix", "forcing", "mass", "damping", "stiffness", "input", "cosine", "sine", "mass_zeroth", "mass_first", "forcing_zeroth", "forcing_first", "speed_matrix", "speed_offset", "speed_rates", "y", "y_dot", "tmp", "this"].iter().map(|name| name.to_string()).collect() };
        for (index, coordinate) in model.coordinates.iter().enumerate() {
            let name = names.fresh(&coordinate.name);
            names.symbols.insert(Symbol::Coordinate(index), name);
        }
        for (index, parameter) in model.parameters.iter().enumerate() {
            let name = names.fresh(&parameter.name);
            names.symbols.insert(Symbol::Parameter(index), name);
        }
        for (index, input) in model.inputs.iter().enumerate() {
            let name = names.fresh(&input.name);
            names.symbols.insert(Symbol::Input(index), name);
        }
        for (index, coordinate) in model.coordinates.iter().enumerate() {
            let name = names.fresh(&format!("{}_dot", coordinate.name));
            names.symbols.insert(Symbol::Rate(index), name);
        }
        names.symbols.insert(Symbol::Time, "t".into());
        // With an independent variable ν, the generated functions' time argument is ν.
        names.symbols.insert(Symbol::Independent, "t".into());
        names.symbols.insert(Symbol::Pi, "::core::f64::consts::PI".into());
        names
    }

    fn fresh(&mut self, wanted: &str) -> String {
        let mut name = wanted.to_string();
        while self.taken.contains(&name) || is_temporary_name(&name) {
            name.push('_');
        }
        self.taken.insert(name.clone());
        name
    }
}

fn is_temporary_name(name: &str) -> bool {
    ["tmp", "part"].iter().any(|prefix| name.strip_prefix(prefix).is_some_and(|digits| !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())))
}

/// `text` without a pair of parentheses that encloses all of it.
fn strip_outer_parentheses(text: String) -> String {
    if !(text.starts_with('(') && text.ends_with(')')) {
        return text;
    }
    let mut depth = 0;
    for (index, character) in text.char_indices() {
        match character {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        if depth == 0 && index + 1 < text.len() {
            return text;
        }
    }
    text[1..text.len() - 1].to_string()
}

fn float_literal(value: Rational) -> String {
    let float = value.to_f64();
    let text = format!("{float:?}");
    if text.contains(['.', 'e', 'E']) { text } else { format!("{text}.0") }
}

/// One generated function body: the outputs' expressions, sharing temporaries.
struct Body<'a> {
    dag: Dag,
    names: &'a Names,
    outputs: Vec<NodeId>,
    before_cse: usize,
}

/// Bodies with more shared temporaries than this are split into part functions.
const SPLIT_ABOVE: usize = 300;

/// Temporaries per part function of a split body.
const PART_SIZE: usize = 200;

impl<'a> Body<'a> {
    fn new(names: &'a Names, outputs: &[&Expr]) -> Body<'a> {
        let mut dag = Dag::default();
        let ids = outputs.iter().map(|expr| dag.insert(expr)).collect();
        Body { dag, names, outputs: ids, before_cse: outputs.iter().map(|expr| tree_operations(expr)).sum() }
    }

    /// The statements (`let` bindings of inputs and temporaries) and one Rust expression per
    /// output.
    fn render(&self, operations: &mut OperationCount) -> (String, Vec<String>) {
        // Reachable nodes and their parent counts.
        let mut uses = vec![0usize; self.dag.nodes.len()];
        let mut reachable = vec![false; self.dag.nodes.len()];
        let mut stack: Vec<NodeId> = self.outputs.clone();
        for output in &self.outputs {
            uses[*output] += 1;
        }
        while let Some(id) = stack.pop() {
            if reachable[id] {
                continue;
            }
            reachable[id] = true;
            for child in self.dag.children(id) {
                uses[child] += 1;
                stack.push(child);
            }
        }
        let mut symbols_used = BTreeSet::new();
        for (id, node) in self.dag.nodes.iter().enumerate() {
            if let (true, Node::Symbol(symbol)) = (reachable[id], node) {
                symbols_used.insert(*symbol);
            }
        }
        let bindings = |receiver: &str| -> String {
            let mut bindings = String::new();
            for symbol in &symbols_used {
                let name = &self.names.symbols[symbol];
                let source = match symbol {
                    Symbol::Coordinate(index) => format!("q[{index}]"),
                    Symbol::Rate(index) => format!("q_dot[{index}]"),
                    Symbol::Parameter(index) => format!("{receiver}.{}", self.names.fields[*index]),
                    Symbol::Input(index) => format!("u[{index}]"),
                    _ => continue,
                };
                let _ = writeln!(bindings, "let {name} = {source};");
            }
            bindings
        };
        let is_shared = |id: usize| reachable[id] && uses[id] > 1 && !matches!(self.dag.nodes[id], Node::Number(_) | Node::Symbol(_));
        let shared_count = (0..self.dag.nodes.len()).filter(|&id| is_shared(id)).count();
        // A very large body is split into part functions over one array of temporaries, so that
        // rustc and LLVM never see one giant function (compile time grows much faster than size).
        let split = shared_count > SPLIT_ABOVE && symbols_used.iter().all(|symbol| matches!(symbol, Symbol::Coordinate(_) | Symbol::Rate(_) | Symbol::Parameter(_) | Symbol::Input(_) | Symbol::Time | Symbol::Independent | Symbol::Pi));
        let mut statements = bindings("self");
        let mut parts: Vec<String> = Vec::new();
        let mut rendered: Vec<Option<String>> = vec![None; self.dag.nodes.len()];
        let mut temporaries = 0;
        let mut after_cse = 0;
        for id in 0..self.dag.nodes.len() {
            if !reachable[id] {
                continue;
            }
            after_cse += self.dag.own_operations(id);
            let text = self.node_text(id, &rendered);
            if is_shared(id) {
                if split {
                    if temporaries % PART_SIZE == 0 {
                        parts.push(String::new());
                    }
                    let name = format!("tmp[{temporaries}]");
                    if let Some(part) = parts.last_mut() {
                        let _ = writeln!(part, "{name} = {};", strip_outer_parentheses(text));
                    }
                    rendered[id] = Some(name);
                } else {
                    let name = format!("tmp{temporaries}");
                    let _ = writeln!(statements, "let {name} = {};", strip_outer_parentheses(text));
                    rendered[id] = Some(name);
                }
                temporaries += 1;
            } else {
                rendered[id] = Some(text);
            }
        }
        if split {
            let uses_kind = |kind: fn(&Symbol) -> bool| symbols_used.iter().any(kind);
            let state = format!("&::lagrange_runtime::nalgebra::SVector<f64, {}>", self.names.coordinates);
            // Only what the body uses: some callers (the linear matrices) have no state at all.
            let mut parameters = vec![format!("this: &{}", self.names.type_name)];
            let mut arguments = vec!["self".to_string()];
            if uses_kind(|symbol| matches!(symbol, Symbol::Time | Symbol::Independent)) {
                parameters.push("t: f64".to_string());
                arguments.push("t".to_string());
            }
            if uses_kind(|symbol| matches!(symbol, Symbol::Coordinate(_))) {
                parameters.push(format!("q: {state}"));
                arguments.push("q".to_string());
            }
            if uses_kind(|symbol| matches!(symbol, Symbol::Rate(_))) {
                parameters.push(format!("q_dot: {state}"));
                arguments.push("q_dot".to_string());
            }
            if uses_kind(|symbol| matches!(symbol, Symbol::Input(_))) {
                parameters.push(format!("u: &::lagrange_runtime::nalgebra::SVector<f64, {}>", self.names.inputs));
                arguments.push("u".to_string());
            }
            parameters.push(format!("tmp: &mut [f64; {temporaries}]"));
            arguments.push("&mut tmp".to_string());
            let mut code = String::new();
            for (index, part) in parts.iter().enumerate() {
                let _ = writeln!(code, "#[inline(never)]\n#[allow(unused_variables)]\nfn part{index}({}) {{\n{}{part}}}", parameters.join(", "), bindings("this"));
            }
            let _ = writeln!(code, "let mut tmp = [0.0f64; {temporaries}];");
            for index in 0..parts.len() {
                let _ = writeln!(code, "part{index}({});", arguments.join(", "));
            }
            statements = format!("{code}{statements}");
        }
        operations.before_cse += self.before_cse;
        operations.after_cse += after_cse;
        let outputs = self.outputs.iter().map(|id| strip_outer_parentheses(rendered[*id].clone().unwrap_or_default())).collect();
        (statements, outputs)
    }

    /// The Rust text of one node, its children already rendered; always parenthesised so
    /// precedence never depends on context (prettyplease keeps the parentheses readable).
    fn node_text(&self, id: NodeId, rendered: &[Option<String>]) -> String {
        let child = |child: &NodeId| rendered[*child].clone().unwrap_or_default();
        match &self.dag.nodes[id] {
            Node::Number(value) => float_literal(*value),
            Node::Symbol(symbol) => self.names.symbols[symbol].clone(),
            Node::Add(terms) => {
                let mut text = String::new();
                for (index, term) in terms.iter().enumerate() {
                    // A term `-1 * rest` is written as a subtraction.
                    let negated = match &self.dag.nodes[*term] {
                        Node::Mul(factors) if factors.len() == 2 && self.dag.nodes[factors[0]] == Node::Number(Rational::integer(-1)) => Some(child(&factors[1])),
                        Node::Number(value) if value.numerator() < 0 => Some(float_literal(Rational::new(-value.numerator(), value.denominator()).unwrap_or(*value))),
                        _ => None,
                    };
                    match (index, negated) {
                        (0, Some(rest)) => text.push_str(&format!("-{rest}")),
                        (0, None) => text.push_str(&child(term)),
                        (_, Some(rest)) => text.push_str(&format!(" - {rest}")),
                        (_, None) => text.push_str(&format!(" + {}", child(term))),
                    }
                }
                format!("({text})")
            }
            Node::Mul(factors) => {
                let mut numerator = Vec::new();
                let mut denominator = Vec::new();
                for factor in factors {
                    match &self.dag.nodes[*factor] {
                        Node::Pow(base, exponent) if self.dag.nodes[*exponent] == Node::Number(Rational::integer(-1)) => denominator.push(child(base)),
                        Node::Number(value) if *value == Rational::integer(-1) => numerator.insert(0, "-1.0".to_string()),
                        _ => numerator.push(child(factor)),
                    }
                }
                let mut text = if numerator.is_empty() { "1.0".to_string() } else { numerator.join(" * ") };
                if text.starts_with("-1.0 * ") {
                    text = format!("-{}", &text["-1.0 * ".len()..]);
                }
                for divisor in denominator {
                    text = format!("{text} / {divisor}");
                }
                format!("({text})")
            }
            Node::Pow(base, exponent) => {
                let base_text = child(base);
                match &self.dag.nodes[*exponent] {
                    Node::Number(value) if *value == Rational::integer(2) => format!("({base_text} * {base_text})"),
                    Node::Number(value) if *value == Rational::integer(-1) => format!("(1.0 / {base_text})"),
                    Node::Number(value) if *value == Rational::new(1, 2).unwrap_or(Rational::ONE) => format!("{base_text}.sqrt()"),
                    Node::Number(value) if *value == Rational::new(-1, 2).unwrap_or(Rational::ONE) => format!("(1.0 / {base_text}.sqrt())"),
                    Node::Number(value) if value.is_integer() => format!("{base_text}.powi({})", value.numerator()),
                    _ => format!("{base_text}.powf({})", child(exponent)),
                }
            }
            Node::Call(function, argument) => format!("{}.{}()", child(argument), function.name()),
        }
    }
}

fn vector_code(size: usize, entries: &[String], name: &str) -> String {
    let mut code = format!("let mut {name} = ::lagrange_runtime::nalgebra::SVector::<f64, {size}>::zeros();\n");
    for (index, entry) in entries.iter().enumerate() {
        if entry != "0.0" {
            let _ = writeln!(code, "{name}[{index}] = {entry};");
        }
    }
    code
}

fn matrix_code(rows: usize, columns: usize, entries: &[String], name: &str) -> String {
    let mut code = format!("let mut {name} = ::lagrange_runtime::nalgebra::SMatrix::<f64, {rows}, {columns}>::zeros();\n");
    for row in 0..rows {
        for column in 0..columns {
            let entry = &entries[row * columns + column];
            if entry != "0.0" {
                let _ = writeln!(code, "{name}[({row}, {column})] = {entry};");
            }
        }
    }
    code
}

/// A function body returning one or more matrices built from `blocks` of expressions.
/// Each block is `(name, rows, columns, entries)`; `columns` is `None` for a vector.
fn function_body(names: &Names, blocks: &[(&str, usize, Option<usize>, Vec<&Expr>)], result: &str, operations: &mut OperationCount) -> String {
    let all: Vec<&Expr> = blocks.iter().flat_map(|block| block.3.iter().copied()).collect();
    let body = Body::new(names, &all);
    let (mut code, outputs) = body.render(operations);
    let mut offset = 0;
    for (name, rows, columns, entries) in blocks {
        let texts = &outputs[offset..offset + entries.len()];
        offset += entries.len();
        code.push_str(&match columns {
            None => vector_code(*rows, texts, name),
            Some(columns) => matrix_code(*rows, *columns, texts, name),
        });
    }
    code.push_str(result);
    code
}

fn scalar_body(names: &Names, expr: &Expr, operations: &mut OperationCount) -> String {
    let body = Body::new(names, &[expr]);
    let (mut code, outputs) = body.render(operations);
    code.push_str(&outputs[0]);
    code
}

fn doc_lines(docs: &str) -> String {
    docs.lines().map(|line| format!("/// {line}\n")).collect()
}

fn array_body(names: &Names, entries: &[Expr], operations: &mut OperationCount) -> String {
    let refs: Vec<&Expr> = entries.iter().collect();
    let body = Body::new(names, &refs);
    let (mut code, outputs) = body.render(operations);
    let _ = write!(code, "[{}]", outputs.join(", "));
    code
}

fn quoted_list(items: &[String]) -> String {
    items.iter().map(|item| format!("{item:?}")).collect::<Vec<_>>().join(", ")
}

/// The inherent functions of the analysis: unknowns, groups, coefficients, nondimensional and
/// reduced systems, characteristic polynomial. Every value is written in the parameters.
fn analysis_impl(model: &Model, plain_names: &Names, linear: &Linear, analysis: &LinearAnalysis, operations: &mut OperationCount) -> String {
    // Inside these functions the unknowns and groups are locals, computed first (the prelude),
    // so the results read as they do in the snapshots and share the groups.
    let mut names = Names::new(model);
    for (index, unknown) in model.operating_point.unknowns.iter().enumerate() {
        let name = names.fresh(&unknown.name);
        names.symbols.insert(Symbol::Unknown(index), name);
    }
    for (index, group) in model.analysis.groups.iter().enumerate() {
        let name = names.fresh(&group.name);
        names.symbols.insert(Symbol::Group(index), name);
    }
    let names = &names;
    let mut prelude = String::new();
    let mut prelude_operations = OperationCount::default();
    for (index, value) in linear.unknowns.iter().enumerate() {
        let _ = writeln!(prelude, "let {} = {{ {} }};", names.symbols[&Symbol::Unknown(index)], scalar_body(names, value, &mut prelude_operations));
    }
    for (index, group) in model.analysis.groups.iter().enumerate() {
        let _ = writeln!(prelude, "let {} = {{ {} }};", names.symbols[&Symbol::Group(index)], scalar_body(names, &model.expand(&group.value), &mut prelude_operations));
    }
    let with_prelude = |body: String| format!("{prelude}{body}");
    let shown = |expr: &Expr| model.display(expr).to_string();
    let mut code = String::new();
    let unknown_names: Vec<String> = model.operating_point.unknowns.iter().map(|unknown| unknown.name.clone()).collect();
    let _ = write!(
        code,
        "/// The operating point's unknowns, solved from the equations of motion: {}.\npub const UNKNOWNS: [&'static str; {}] = [{}];\n",
        model.operating_point.unknowns.iter().zip(&linear.unknowns).map(|(unknown, value)| format!("`{} = {}`", unknown.name, shown(value))).collect::<Vec<_>>().join(", "),
        unknown_names.len(),
        quoted_list(&unknown_names)
    );
    let _ = write!(code, "/// The values of [`Self::UNKNOWNS`].\npub fn unknowns(&self) -> [f64; {}] {{ {} }}\n", linear.unknowns.len(), array_body(plain_names, &linear.unknowns, operations));
    let cyclic: Vec<String> = analysis.cyclic.iter().map(|&index| model.coordinates[index].name.clone()).collect();
    let _ = write!(code, "/// The cyclic coordinates, eliminated in [`Self::reduced_linear`] by their first integrals.\npub const CYCLIC_COORDINATES: [&'static str; {}] = [{}];\n", cyclic.len(), quoted_list(&cyclic));
    let group_names: Vec<String> = model.analysis.groups.iter().map(|group| group.name.clone()).collect();
    let group_texts: Vec<String> = model.analysis.groups.iter().map(|group| shown(&group.value)).collect();
    let group_symbols: Vec<Expr> = (0..group_names.len()).map(|index| Expr::Symbol(Symbol::Group(index))).collect();
    let g = group_names.len();
    let _ = write!(
        code,
        "/// The named groups.\npub const GROUPS: [&'static str; {g}] = [{}];\n/// Their definitions.\npub const GROUP_EXPRESSIONS: [&'static str; {g}] = [{}];\n/// Their values.\npub fn groups(&self) -> [f64; {g}] {{ {} }}\n",
        quoted_list(&group_names),
        quoted_list(&group_texts),
        with_prelude(array_body(names, &group_symbols, operations))
    );
    let coefficient_names: Vec<String> = model.analysis.coefficients.iter().map(|coefficient| coefficient.name.clone()).collect();
    let coefficient_texts: Vec<String> = analysis.coefficients.iter().map(shown).collect();
    let coefficient_places: Vec<String> = model.analysis.coefficients.iter().map(|coefficient| shown(&coefficient.value)).collect();
    let c = coefficient_names.len();
    let _ = write!(
        code,
        "/// The named coefficients.\npub const COEFFICIENTS: [&'static str; {c}] = [{}];\n/// Their places in the linear equations, as the model names them.\npub const COEFFICIENT_PLACES: [&'static str; {c}] = [{}];\n/// Their derived values, in the groups.\npub const COEFFICIENT_EXPRESSIONS: [&'static str; {c}] = [{}];\n/// Their values.\npub fn coefficients(&self) -> [f64; {c}] {{ {} }}\n",
        quoted_list(&coefficient_names),
        quoted_list(&coefficient_places),
        quoted_list(&coefficient_texts),
        with_prelude(array_body(names, &analysis.coefficients, operations))
    );
    let time_rate = model.analysis.nondimensional.as_ref().map_or(Expr::one(), |form| model.expand(&form.time_rate));
    let _ = write!(code, "/// Seconds (model time units) per unit of the analysed time τ.\npub fn time_scale(&self) -> f64 {{ {} }}\n", with_prelude(scalar_body(names, &(Expr::one() / time_rate), operations)));
    let system_function = |name: &str, doc: &str, system: &crate::System, operations: &mut OperationCount| -> String {
        let n = system.coordinates.len();
        let flat = |rows: &Vec<Vec<Expr>>| -> Vec<Expr> { rows.iter().flatten().map(|entry| model.expand(entry)).collect() };
        let (mass, damping, stiffness) = (flat(&system.mass), flat(&system.damping), flat(&system.stiffness));
        let ty = format!("::lagrange_runtime::nalgebra::SMatrix<f64, {n}, {n}>");
        let body = function_body(names, &[("mass", n, Some(n), mass.iter().collect()), ("damping", n, Some(n), damping.iter().collect()), ("stiffness", n, Some(n), stiffness.iter().collect())], "(mass, damping, stiffness)", operations);
        format!("/// {doc}\npub fn {name}(&self) -> ({ty}, {ty}, {ty}) {{ {} }}\n", with_prelude(body))
    };
    let form = if analysis.nondimensional { "nondimensional" } else { "dimensional" };
    code.push_str(&system_function("analysed_linear", &format!("`(M, C, K)` of the {form} linear equations over all coordinates, in the analysed time."), &analysis.system, operations));
    if let Some(reduced) = &analysis.reduced {
        let reduced_names: Vec<String> = reduced.coordinates.iter().map(|&index| model.coordinates[index].name.clone()).collect();
        let _ = write!(code, "/// The coordinates of [`Self::reduced_linear`].\npub const REDUCED_COORDINATES: [&'static str; {}] = [{}];\n", reduced_names.len(), quoted_list(&reduced_names));
        code.push_str(&system_function("reduced_linear", &format!("`(M, C, K)` of the {form} linear equations with the cyclic coordinates eliminated (their first integrals held at zero)."), reduced, operations));
    }
    if !analysis.characteristic_polynomial.is_empty() {
        let texts: Vec<String> = analysis.characteristic_polynomial.iter().map(shown).collect();
        let d = texts.len();
        let _ = write!(
            code,
            "/// The coefficients of `det(Mλ² + Cλ + K) / λ^{zeros}` of [`Self::analysed_linear`] (the zero roots of the cyclic coordinates removed), ascending in λ, in the groups.\npub const CHARACTERISTIC_POLYNOMIAL: [&'static str; {d}] = [{}];\n/// Their values, ascending in λ.\npub fn characteristic_polynomial(&self) -> [f64; {d}] {{ {} }}\n",
            quoted_list(&texts),
            with_prelude(array_body(names, &analysis.characteristic_polynomial, operations)),
            zeros = 2 * analysis.cyclic.len()
        );
    }
    if analysis.characteristic_factors.len() > 1 {
        let texts: Vec<String> = analysis.characteristic_factors.iter().map(|factor| factor.iter().map(|coefficient| format!("({})", shown(coefficient))).enumerate().map(|(power, text)| format!("{text}*λ^{power}")).collect::<Vec<_>>().join(" + ")).collect();
        let types: Vec<String> = analysis.characteristic_factors.iter().map(|factor| format!("[f64; {}]", factor.len())).collect();
        let all: Vec<Expr> = analysis.characteristic_factors.iter().flatten().cloned().collect();
        let refs: Vec<&Expr> = all.iter().collect();
        let (mut body, outputs) = Body::new(names, &refs).render(operations);
        let mut offset = 0;
        let mut arrays = Vec::new();
        for factor in &analysis.characteristic_factors {
            arrays.push(format!("[{}]", outputs[offset..offset + factor.len()].join(", ")));
            offset += factor.len();
        }
        let _ = write!(body, "({})", arrays.join(", "));
        let _ = write!(
            code,
            "/// The factors of [`Self::CHARACTERISTIC_POLYNOMIAL`] over the rationals, as polynomials in λ.\npub const CHARACTERISTIC_FACTORS: [&'static str; {count}] = [{}];\n/// Their coefficients, ascending in λ, lowest degree first; their product is [`Self::characteristic_polynomial`].\npub fn characteristic_factors(&self) -> ({}) {{ {} }}\n",
            quoted_list(&texts),
            types.join(", "),
            with_prelude(body),
            count = texts.len()
        );
    }
    if let Some((cosine, sine)) = &analysis.forcing {
        let n = cosine.len();
        let small = model.analysis.small_parameter.map_or_else(String::new, |index| model.parameters[index].name.clone());
        let variable = if model.independent.is_some() { model.symbol_name(Symbol::Independent) } else { "t".to_string() };
        let body = function_body(names, &[("cosine", n, None, cosine.iter().collect()), ("sine", n, None, sine.iter().collect())], "(cosine, sine)", operations);
        let ty = format!("::lagrange_runtime::nalgebra::SVector<f64, {n}>");
        let _ = write!(
            code,
            "/// The forcing of [`Self::analysed_linear`] per unit `{small}`, first order in `{small}` with the matrices at `{small} = 0`: `M q'' + C q' + K q = {small} (cosine cos {variable} + sine sin {variable})`. Returns `(cosine, sine)`.\npub fn small_parameter_forcing(&self) -> ({ty}, {ty}) {{ {} }}\n",
            with_prelude(body)
        );
    }
    *operations += prelude_operations;
    format!("#[allow(unused_variables, unused_mut, clippy::all)]\nimpl {} {{\n{code}}}\n", model.name)
}

/// The text of `generated/<model>.rs`; `linear` is the linearisation and its analysis, absent
/// for a model without an operating point.
pub fn emit(model: &Model, source: &str, equations: &Equations, linear: Option<(&Linear, &LinearAnalysis)>) -> Emitted {
    let names = Names::new(model);
    let mut operations = OperationCount::default();
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let nx = 2 * nq;
    let ty = &model.name;
    let matrix = row_major;
    // A partially linearised model's equations are M = M₀ + M₁, f = f₀ + f₁.
    let (mass_entries, forcing_entries) = match &equations.first_order {
        Some(first) => (
            matrix(&equations.mass_matrix).into_iter().zip(matrix(&first.mass_matrix)).map(|(zeroth, first)| zeroth + first).collect::<Vec<_>>(),
            equations.forcing.iter().zip(&first.forcing).map(|(zeroth, first)| zeroth.clone() + first.clone()).collect::<Vec<_>>(),
        ),
        None => (matrix(&equations.mass_matrix), equations.forcing.clone()),
    };
    let mass_refs: Vec<&Expr> = mass_entries.iter().collect();

    let mass_matrix = function_body(&names, &[("mass_matrix", nq, Some(nq), mass_refs.clone())], "mass_matrix", &mut operations);
    let mut mass_and_forcing_operations = OperationCount::default();
    let mass_and_forcing = if equations.first_order.is_some() {
        // The parts are computed once, in `first_order_parts`.
        "let (mass_zeroth, mass_first, forcing_zeroth, forcing_first) = self.first_order_parts(t, q, q_dot, u);\n(mass_zeroth + mass_first, forcing_zeroth + forcing_first)".to_string()
    } else {
        function_body(
            &names,
            &[("mass_matrix", nq, Some(nq), mass_refs), ("forcing", nq, None, forcing_entries.iter().collect())],
            "(mass_matrix, forcing)",
            &mut mass_and_forcing_operations,
        )
    };
    operations += mass_and_forcing_operations;
    let kinetic = scalar_body(&names, &equations.kinetic, &mut operations);
    let potential = scalar_body(&names, &equations.potential, &mut operations);
    let dissipation = scalar_body(&names, &equations.dissipation, &mut operations);
    let state = format!("&::lagrange_runtime::nalgebra::SVector<f64, {nq}>");
    let input = format!("&::lagrange_runtime::nalgebra::SVector<f64, {nu}>");
    let (first_order_code, accelerations) = match &equations.first_order {
        Some(first) => first_order_impl(&names, model, equations, first, &state, &input, &mut operations),
        None => (String::new(), String::new()),
    };
    let speeds_code = match &equations.speeds {
        Some(speeds) => speeds_impl(&names, model, speeds, &input, &mut operations),
        None => String::new(),
    };
    let applied_code = if equations.applied_forces.is_empty() {
        String::new()
    } else {
        let body = function_body(&names, &[("forcing", nq, None, equations.applied_forces.iter().collect())], "forcing", &mut operations);
        format!(
            "#[allow(unused_variables, unused_mut, clippy::all)]\nimpl {ty} {{\n/// The generalized forces of the applied forces, `Q + ∂P/∂q̇` (the power's forces times their partial velocities), exact.\npub fn generalized_forces(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> ::lagrange_runtime::nalgebra::SVector<f64, {nq}> {{ {body} }}\n}}\n"
        )
    };
    let linear_code = match linear {
        Some((linear, analysis)) => linear_impl(&names, model, linear, analysis, &mut operations),
        None => String::new(),
    };
    let quoted = |list: &[lagrange_syntax::Declaration]| list.iter().map(|declaration| format!("{:?}", declaration.name)).collect::<Vec<_>>().join(", ");
    let fields: String = model.parameters.iter().map(|parameter| format!("{}pub {}: f64,\n", doc_lines(&parameter.docs), parameter.name)).collect();
    let model_docs = if model.docs.is_empty() { format!("/// The model `{ty}`.\n") } else { doc_lines(&model.docs) };
    let code = format!(
        r#"
{model_docs}///
/// Generated from the model's energies by `cargo xtask generate`; the fields are its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct {ty} {{
{fields}}}

#[allow(unused_variables, unused_mut, clippy::all)]
impl {ty} {{
    /// The fingerprint of the model this code was generated from.
    pub const FINGERPRINT: &'static str = "{fingerprint}";
    /// The generalized coordinates, in state order.
    pub const COORDINATES: [&'static str; {nq}] = [{coordinates}];
    /// The parameters, in declaration order.
    pub const PARAMETERS: [&'static str; {np}] = [{parameters}];
    /// The inputs, in order.
    pub const INPUTS: [&'static str; {nu}] = [{inputs}];
    /// The number of generalized coordinates.
    pub const NQ: usize = {nq};
    /// The number of states, `2 NQ`.
    pub const NX: usize = {nx};
    /// The number of inputs.
    pub const NU: usize = {nu};
}}

#[allow(unused_variables, unused_mut, clippy::all)]
impl ::lagrange_runtime::Mechanical<{nq}, {nu}> for {ty} {{
    fn mass_matrix(&self, t: f64, q: {state}) -> ::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}> {{
        {mass_matrix}
    }}

    fn mass_matrix_and_forcing(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> (::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}>, ::lagrange_runtime::nalgebra::SVector<f64, {nq}>) {{
        {mass_and_forcing}
    }}

    fn kinetic_energy(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> f64 {{
        {kinetic}
    }}

    fn potential_energy(&self, t: f64, q: {state}, u: {input}) -> f64 {{
        {potential}
    }}

    fn dissipation(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> f64 {{
        {dissipation}
    }}
{accelerations}}}

impl ::lagrange_runtime::StateSpace<{nx}, {nu}> for {ty} {{
    fn rhs(&self, t: f64, x: &::lagrange_runtime::nalgebra::SVector<f64, {nx}>, u: {input}) -> Result<::lagrange_runtime::nalgebra::SVector<f64, {nx}>, ::lagrange_runtime::Error> {{
        ::lagrange_runtime::second_order_rhs(self, t, x, u)
    }}
}}

{linear_code}
{first_order_code}
{speeds_code}
{applied_code}
"#,
        fingerprint = fingerprint(model),
        coordinates = quoted(&model.coordinates),
        parameters = quoted(&model.parameters),
        inputs = quoted(&model.inputs),
        np = model.parameters.len(),
    );
    let formatted = match syn::parse_file(&code) {
        Ok(file) => prettyplease::unparse(&file),
        // Unparseable output is a bug in this module; keep the raw text so it can be read.
        Err(error) => format!("// emit error: {error}\n{code}"),
    };
    let text = format!(
        "{GENERATED_HEADER}\n{}\n// model `{ty}` from {source}; {nq} coordinates, {nu} inputs; operations {} before CSE, {} after\n\n{formatted}",
        fingerprint_line(&fingerprint(model)),
        operations.before_cse,
        operations.after_cse
    );
    Emitted { text, operations, mass_and_forcing: mass_and_forcing_operations }
}

/// A matrix's entries, row by row.
fn row_major(rows: &Vec<Vec<Expr>>) -> Vec<Expr> {
    rows.iter().flat_map(|row| row.iter().cloned()).collect()
}

/// The `Linearized` impl and the analysis of a model with an operating point.
fn linear_impl(names: &Names, model: &Model, linear: &Linear, analysis: &LinearAnalysis, operations: &mut OperationCount) -> String {
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let nx = 2 * nq;
    let ty = &model.name;
    let matrix = row_major;
    // The operating point's unknowns are written out in the parameters.
    let resolve = |expr: &Expr| -> Expr {
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Unknown(index) => linear.unknowns[index].clone(),
            other => Expr::Symbol(other),
        })
    };
    let resolve_matrix = |rows: &Vec<Vec<Expr>>| -> Vec<Vec<Expr>> { rows.iter().map(|row| row.iter().map(resolve).collect()).collect() };
    let linear = &Linear {
        operating_point: lagrange_syntax::OperatingPoint {
            coordinates: linear.operating_point.coordinates.iter().map(resolve).collect(),
            ..linear.operating_point.clone()
        },
        unknowns: linear.unknowns.clone(),
        forcing: linear.forcing.clone(),
        mass: resolve_matrix(&linear.mass),
        damping: resolve_matrix(&linear.damping),
        stiffness: resolve_matrix(&linear.stiffness),
        input: resolve_matrix(&linear.input),
    };
    let point = &linear.operating_point;
    let operating_point = function_body(
        names,
        &[("q", nq, None, point.coordinates.iter().collect()), ("q_dot", nq, None, point.rates.iter().collect()), ("u", nu, None, point.inputs.iter().collect())],
        "(q, q_dot, u)",
        operations,
    );
    let linear_block = |name: &str, rows: &Vec<Vec<Expr>>, columns: usize, operations: &mut OperationCount| {
        let entries = matrix(rows);
        function_body(names, &[(name, nq, Some(columns), entries.iter().collect())], name, operations)
    };
    let linear_mass = linear_block("mass", &linear.mass, nq, operations);
    let linear_damping = linear_block("damping", &linear.damping, nq, operations);
    let linear_stiffness = linear_block("stiffness", &linear.stiffness, nq, operations);
    let linear_input = linear_block("input", &linear.input, nu, operations);
    let analysis_code = if analysis.is_trivial(model) { String::new() } else { analysis_impl(model, names, linear, analysis, operations) };
    format!(
        r#"#[allow(unused_variables, unused_mut, clippy::all)]
impl ::lagrange_runtime::Linearized<{nq}, {nx}, {nu}> for {ty} {{
    fn operating_point(&self) -> (::lagrange_runtime::nalgebra::SVector<f64, {nq}>, ::lagrange_runtime::nalgebra::SVector<f64, {nq}>, ::lagrange_runtime::nalgebra::SVector<f64, {nu}>) {{
        {operating_point}
    }}

    fn linear_mass(&self) -> ::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}> {{
        {linear_mass}
    }}

    fn linear_damping(&self) -> ::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}> {{
        {linear_damping}
    }}

    fn linear_stiffness(&self) -> ::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}> {{
        {linear_stiffness}
    }}

    fn linear_input(&self) -> ::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nu}> {{
        {linear_input}
    }}
}}

{analysis_code}
"#
    )
}

/// The first-order parts of a partially linearised model and its `accelerations` override.
fn first_order_impl(names: &Names, model: &Model, equations: &Equations, first: &crate::FirstOrder, state: &str, input: &str, operations: &mut OperationCount) -> (String, String) {
    let nq = model.coordinates.len();
    let matrix = row_major;
    let (mass_zeroth, mass_first) = (matrix(&equations.mass_matrix), matrix(&first.mass_matrix));
    let body = function_body(
        names,
        &[
            ("mass_zeroth", nq, Some(nq), mass_zeroth.iter().collect()),
            ("mass_first", nq, Some(nq), mass_first.iter().collect()),
            ("forcing_zeroth", nq, None, equations.forcing.iter().collect()),
            ("forcing_first", nq, None, first.forcing.iter().collect()),
        ],
        "(mass_zeroth, mass_first, forcing_zeroth, forcing_first)",
        operations,
    );
    let linear_in: Vec<String> = model.formulation.linear_in.iter().map(|&index| format!("{:?}", model.coordinates[index].name)).collect();
    let matrix_type = format!("::lagrange_runtime::nalgebra::SMatrix<f64, {nq}, {nq}>");
    let vector_type = format!("::lagrange_runtime::nalgebra::SVector<f64, {nq}>");
    let code = format!(
        r#"#[allow(unused_variables, unused_mut, clippy::all)]
impl {ty} {{
    /// The coordinates the equations are first order in (jointly with their rates).
    pub const FIRST_ORDER_IN: [&'static str; {count}] = [{names}];

    /// `(M₀, M₁, f₀, f₁)`: the mass matrix and forcing at zero deformation and their parts
    /// linear in the deformation; `M = M₀ + M₁`, `f = f₀ + f₁`.
    pub fn first_order_parts(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> ({matrix_type}, {matrix_type}, {vector_type}, {vector_type}) {{
        {body}
    }}
}}
"#,
        ty = model.name,
        count = linear_in.len(),
        names = linear_in.join(", "),
    );
    let accelerations = format!(
        r#"
    /// The first-order Taylor expansion of `M⁻¹f` in the deformation:
    /// `M₀⁻¹f₀ + M₀⁻¹(f₁ − M₁M₀⁻¹f₀)`.
    fn accelerations(&self, t: f64, q: {state}, q_dot: {state}, u: {input}) -> Result<{vector_type}, ::lagrange_runtime::Error> {{
        let (mass_zeroth, mass_first, forcing_zeroth, forcing_first) = self.first_order_parts(t, q, q_dot, u);
        ::lagrange_runtime::first_order_accelerations(mass_zeroth, &mass_first, &forcing_zeroth, &forcing_first)
    }}
"#
    );
    (code, accelerations)
}

/// The generalized speeds' kinematics and the first-order system in the model's state layout.
fn speeds_impl(names: &Names, model: &Model, speeds: &crate::SpeedKinematics, input: &str, operations: &mut OperationCount) -> String {
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let count = speeds.replaced.len();
    let layout = &model.formulation.state_layout;
    let ny = layout.len();
    let entries = row_major(&speeds.matrix);
    let kinematics = function_body(
        names,
        &[("speed_matrix", count, Some(count), entries.iter().collect()), ("speed_offset", count, None, speeds.offset.iter().collect())],
        "(speed_matrix, speed_offset)",
        operations,
    );
    let rates = function_body(names, &[("speed_rates", count, None, speeds.rate_at_rest.iter().collect())], "speed_rates", operations);
    let speed_names: Vec<String> = model.formulation.speeds.iter().map(|speed| format!("{:?}", speed.name)).collect();
    let layout_names: Vec<String> = layout.iter().map(|&entry| format!("{:?}", model.state_entry_name(entry))).collect();
    let mut unpack = String::new();
    let mut pack = String::new();
    for (position, entry) in layout.iter().enumerate() {
        match *entry {
            StateEntry::Coordinate(index) => {
                let _ = writeln!(unpack, "q[{index}] = y[{position}];");
                let _ = writeln!(pack, "y_dot[{position}] = q_dot[{index}];");
            }
            StateEntry::Rate(index) => {
                let _ = writeln!(unpack, "q_dot[{index}] = y[{position}];");
                let _ = writeln!(pack, "y_dot[{position}] = q_ddot[{index}];");
            }
            StateEntry::Speed(index) => {
                let _ = writeln!(unpack, "speeds[{index}] = y[{position}];");
                let _ = writeln!(pack, "y_dot[{position}] = speed_rates[{index}];");
            }
        }
    }
    let replaced_rates: String = speeds.replaced.iter().enumerate().map(|(k, index)| format!("q_dot[{index}] = replaced[{k}];\n")).collect();
    let replaced_accelerations: Vec<String> = speeds.replaced.iter().map(|index| format!("q_ddot[{index}]")).collect();
    let vector = |size: usize| format!("::lagrange_runtime::nalgebra::SVector<f64, {size}>");
    let state = vector(nq);
    format!(
        r#"#[allow(unused_variables, unused_mut, clippy::all)]
impl {ty} {{
    /// The generalized speeds.
    pub const SPEEDS: [&'static str; {count}] = [{speed_names}];
    /// The first-order state of [`Self::speed_state_rhs`], in order.
    pub const SPEED_STATE: [&'static str; {ny}] = [{layout_names}];

    /// `(W, Z)` of the speeds `u = W q̇_r + Z`, over the rates they replace.
    pub fn speed_kinematics(&self, t: f64, q: &{state}, u: {input}) -> (::lagrange_runtime::nalgebra::SMatrix<f64, {count}, {count}>, {speed_vector}) {{
        {kinematics}
    }}

    /// `b` of the speeds' rates `u̇ = W q̈_r + b`: `du/dt` at zero accelerations.
    pub fn speed_rates_at_rest(&self, t: f64, q: &{state}, q_dot: &{state}, u: {input}) -> {speed_vector} {{
        {rates}
    }}

    /// The right-hand side of the first-order system in [`Self::SPEED_STATE`]: the replaced
    /// rates from the speeds (`W q̇_r = u − Z`), the accelerations from the equations of
    /// motion, and the speeds' rates `W q̈_r + b`.
    pub fn speed_state_rhs(&self, t: f64, y: &{state_y}, u: {input}) -> Result<{state_y}, ::lagrange_runtime::Error> {{
        let mut q = <{state}>::zeros();
        let mut q_dot = <{state}>::zeros();
        let mut speeds = <{speed_vector}>::zeros();
        {unpack}
        let (speed_matrix, speed_offset) = self.speed_kinematics(t, &q, u);
        let replaced = ::lagrange_runtime::solve_general(speed_matrix, &(speeds - speed_offset))?;
        {replaced_rates}
        let q_ddot = ::lagrange_runtime::Mechanical::<{nq}, {nu}>::accelerations(self, t, &q, &q_dot, u)?;
        let speed_rates = speed_matrix * <{speed_vector}>::from([{replaced_accelerations}]) + self.speed_rates_at_rest(t, &q, &q_dot, u);
        let mut y_dot = <{state_y}>::zeros();
        {pack}
        Ok(y_dot)
    }}
}}
"#,
        ty = model.name,
        speed_names = speed_names.join(", "),
        layout_names = layout_names.join(", "),
        speed_vector = vector(count),
        state_y = vector(ny),
        replaced_accelerations = replaced_accelerations.join(", "),
    )
}
