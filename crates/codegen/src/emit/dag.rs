//! The first stage of emission: a generated body's expressions as one hash-consed DAG, equal
//! subexpressions one node, then parts of them shared too (common-pair elimination, the model's
//! own definitions found again, sines and cosines of angle sums through the single angles'),
//! and the names of the temporaries that hold what is shared. Nothing here knows of tokens.

use crate::definitions::NamedDefinition;
use lagrange_syntax::{Expr, Function, Rational, Symbol};
use proc_macro2::Ident;
use rustc_hash::FxHashMap;
use std::collections::{BTreeMap, BTreeSet, HashMap};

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

/// A node's index in its [`Dag`].
pub(super) type NodeId = usize;

/// A node of the DAG, its operands by id.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(super) enum Node {
    Number(Rational),
    Symbol(Symbol),
    Add(Vec<NodeId>),
    Mul(Vec<NodeId>),
    Pow(NodeId, NodeId),
    Call(lagrange_syntax::Function, NodeId),
}

impl Node {
    fn children(&self) -> Vec<NodeId> {
        match self {
            Node::Number(_) | Node::Symbol(_) => Vec::new(),
            Node::Add(items) | Node::Mul(items) => items.clone(),
            Node::Pow(base, exponent) => vec![*base, *exponent],
            Node::Call(_, argument) => vec![*argument],
        }
    }
}

/// A hash-consed expression DAG: equal subexpressions get one id, and ids are topologically
/// ordered (children before parents).
#[derive(Default)]
pub(super) struct Dag {
    pub(super) nodes: Vec<Node>,
    ids: FxHashMap<Node, NodeId>,
    /// The node of each [`Symbol::Shared`] quantity inserted so far: a shared quantity is its
    /// value's node, so it is computed once however many expressions use it.
    shared: HashMap<usize, NodeId>,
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
            Expr::Number(value) => Node::Number(value.clone()),
            Expr::Symbol(Symbol::Shared(index)) => match self.shared.get(index) {
                Some(&id) => return id,
                None => Node::Symbol(Symbol::Shared(*index)),
            },
            Expr::Symbol(symbol) => Node::Symbol(*symbol),
            Expr::Add(terms) => Node::Add(terms.iter().map(|term| self.insert(term)).collect()),
            Expr::Mul(factors) => Node::Mul(factors.iter().map(|factor| self.insert(factor)).collect()),
            Expr::Pow(base, exponent) => Node::Pow(self.insert(base), self.insert(exponent)),
            Expr::Call(function, argument) => Node::Call(*function, self.insert(argument)),
        };
        self.intern(node)
    }

    /// Inserts the shared quantities `exprs` reach, transitively, in index order: each one's
    /// value refers only to earlier ones, so no insertion recurses through another (a chain of
    /// them can be longer than the stack allows). Returns the operations of those inserted,
    /// each counted once.
    fn insert_shared(&mut self, exprs: &[&Expr], shared: &[Expr]) -> usize {
        let mut needed = BTreeSet::new();
        let mut pending: Vec<usize> = Vec::new();
        let mut note = |expr: &Expr, pending: &mut Vec<usize>| {
            for symbol in expr.symbols() {
                if let Symbol::Shared(index) = symbol {
                    if index < shared.len() && needed.insert(index) {
                        pending.push(index);
                    }
                }
            }
        };
        for expr in exprs {
            note(expr, &mut pending);
        }
        while let Some(index) = pending.pop() {
            note(&shared[index], &mut pending);
        }
        let mut operations = 0;
        for index in needed {
            let id = self.insert(&shared[index]);
            self.shared.insert(index, id);
            operations += shared[index].operations();
        }
        operations
    }

    pub(super) fn children(&self, id: NodeId) -> Vec<NodeId> {
        self.nodes[id].children()
    }

    /// Operations of one node, as [`Expr::operations`] counts them in a tree. A product's factor
    /// −1 is free: it makes the sum that holds the product subtract it (`a − b` is one
    /// operation, as peers count it).
    pub(super) fn own_operations(&self, id: NodeId) -> usize {
        match &self.nodes[id] {
            Node::Number(_) | Node::Symbol(_) => 0,
            Node::Add(items) => items.len().saturating_sub(1),
            Node::Mul(items) => items
                .iter()
                .filter(|&&item| self.nodes[item] != Node::Number(Rational::integer(-1)))
                .count()
                .saturating_sub(1),
            Node::Pow(..) | Node::Call(..) => 1,
        }
    }
}

/// Rounds of [`Dag::with_common_pairs`] at most (each makes the pairs of one count; a round
/// costs what it changes, since the counts are kept up to date).
const MAX_PAIR_ROUNDS: usize = 4096;

/// Sums and products with more operands than this are left out of pair counting (their pairs
/// grow quadratically; the sums and products that share pairs are short).
const MAX_PAIRED_OPERANDS: usize = 64;

/// Pair counts of the sums and products reachable from the outputs, kept up to date as nodes
/// change instead of recounted every round (a round changes a few nodes of a large DAG).
#[derive(Default)]
struct PairCounts {
    /// (is a product, first, second) → how many nodes hold both.
    counts: FxHashMap<(bool, NodeId, NodeId), usize>,
    /// The pairs held by two nodes or more, by count then pair: the most frequent pairs of a
    /// round are the last count's, in order.
    frequent: BTreeSet<(usize, (bool, NodeId, NodeId))>,
    /// (is a product, operand) → the nodes that hold it, in id order.
    holders: FxHashMap<(bool, NodeId), BTreeSet<NodeId>>,
}

impl PairCounts {
    /// The distinct operands a node is counted by, if it is a sum or product that takes part.
    fn operands(nodes: &[Node], node: &Node) -> Option<(bool, Vec<NodeId>)> {
        let (product, items) = match node {
            Node::Add(items) => (false, items),
            Node::Mul(items) => (true, items),
            _ => return None,
        };
        // A two-operand node counts as a holder of its pair (and then stands for it).
        if items.len() < 2 || items.len() > MAX_PAIRED_OPERANDS {
            return None;
        }
        // A product's −1 is not paired: in a sum it is a subtraction, which costs nothing, and
        // `a - l1 * b` reads better than `a + minus_l1 * b`.
        let distinct: BTreeSet<NodeId> = items
            .iter()
            .copied()
            .filter(|&item| !(product && nodes[item] == Node::Number(Rational::integer(-1))))
            .collect();
        Some((product, distinct.into_iter().collect()))
    }

    /// Counts (`add`) or uncounts the node `id`, held by the distinct operands given.
    fn update(&mut self, id: NodeId, (product, distinct): &(bool, Vec<NodeId>), add: bool) {
        for (position, &first) in distinct.iter().enumerate() {
            let holders = self.holders.entry((*product, first)).or_default();
            if add {
                holders.insert(id);
            } else {
                holders.remove(&id);
            }
            for &second in &distinct[position + 1..] {
                let pair = (*product, first, second);
                let count = self.counts.entry(pair).or_default();
                let old = *count;
                *count = if add { old + 1 } else { old.saturating_sub(1) };
                let new = *count;
                if new == 0 {
                    self.counts.remove(&pair);
                }
                if old >= 2 {
                    self.frequent.remove(&(old, pair));
                }
                if new >= 2 {
                    self.frequent.insert((new, pair));
                }
            }
        }
    }
}

impl Dag {
    /// Common-pair elimination: a pair of operands that occurs together in several sums (or
    /// several products) becomes a node of its own, shared by all of them, most frequent pairs
    /// first, one count per round, until no pair occurs twice. Hash-consing shares only equal
    /// subexpressions; this shares parts of them, so the chain's mass sums `m_j + … + m_n`
    /// become suffix sums and its `μ_j l_i l_j` one product used by M and f. Returns the new DAG
    /// (rebuilt, so ids stay topological) and the outputs' ids in it.
    fn with_common_pairs(self, outputs: &[NodeId]) -> (Dag, Vec<NodeId>) {
        let mut nodes = self.nodes;
        // What the outputs reach only grows: a pair replaces two operands by a node of both.
        let reachable = reachable_from(&nodes, outputs);
        let mut pairs = PairCounts::default();
        for id in (0..nodes.len()).filter(|&id| reachable[id]) {
            if let Some(operands) = PairCounts::operands(&nodes, &nodes[id]) {
                pairs.update(id, &operands, true);
            }
        }
        for _round in 0..MAX_PAIR_ROUNDS {
            // Only the most frequent pairs in a round: a pair made now changes the counts of the
            // pairs it takes part in (the chain's `(m11 + m12) + m10` is counted next round).
            let Some(&(best, _)) = pairs.frequent.last() else { break };
            let candidates: Vec<(bool, NodeId, NodeId)> =
                pairs.frequent.range((best, (false, 0, 0))..).map(|(_, pair)| *pair).collect();
            // The round's counts and holders are those at its start; the nodes it changes, with
            // the operands they were counted by, and the nodes it makes are counted at its end.
            let mut changed: BTreeMap<NodeId, Option<(bool, Vec<NodeId>)>> = BTreeMap::new();
            let mut made: Vec<NodeId> = Vec::new();
            for (product, first, second) in candidates {
                let Some(first_holders) = pairs.holders.get(&(product, first)) else { continue };
                // Verified again: earlier pairs of this round may have taken an operand away.
                let holding: Vec<NodeId> = first_holders
                    .iter()
                    .copied()
                    .filter(|&id| match &nodes[id] {
                        Node::Add(items) | Node::Mul(items) => items.contains(&first) && items.contains(&second),
                        _ => false,
                    })
                    .collect();
                if holding.len() < 2 {
                    continue;
                }
                let (exact, larger): (Vec<NodeId>, Vec<NodeId>) = holding
                    .into_iter()
                    .partition(|&id| matches!(&nodes[id], Node::Add(items) | Node::Mul(items) if items.len() == 2));
                if larger.is_empty() {
                    continue;
                }
                // The pair is the existing two-operand node where there is one.
                let pair = match exact.first() {
                    Some(&existing) => existing,
                    None => {
                        nodes.push(if product {
                            Node::Mul(vec![first, second])
                        } else {
                            Node::Add(vec![first, second])
                        });
                        made.push(nodes.len() - 1);
                        nodes.len() - 1
                    }
                };
                for id in larger {
                    changed.entry(id).or_insert_with(|| PairCounts::operands(&nodes, &nodes[id]));
                    if let Node::Add(items) | Node::Mul(items) = &mut nodes[id] {
                        let at = items.iter().position(|&item| item == first || item == second).unwrap_or(0);
                        let other = if items[at] == first { second } else { first };
                        items[at] = pair;
                        if let Some(other_at) = items.iter().position(|&item| item == other) {
                            items.remove(other_at);
                        }
                    }
                }
            }
            if changed.is_empty() {
                break;
            }
            for (id, before) in changed {
                if let Some(before) = before {
                    pairs.update(id, &before, false);
                }
                if let Some(after) = PairCounts::operands(&nodes, &nodes[id]) {
                    pairs.update(id, &after, true);
                }
            }
            for id in made {
                if let Some(operands) = PairCounts::operands(&nodes, &nodes[id]) {
                    pairs.update(id, &operands, true);
                }
            }
        }
        let (dag, ids, _) = rebuild(&nodes, outputs);
        (dag, ids)
    }

    /// The model's definitions found in the outputs: a sum (product) whose terms (factors)
    /// include all of a definition's becomes the definition plus (times) the rest, so that
    /// the definition is computed once, under its own name (`total_mass = m_b + 2 m_rod`, and
    /// `mu = m1 m2 / (m1 + m2)` in `mu l l_dot`). Values and the outputs' ids are unchanged;
    /// ids are no longer topological. Returns the DAG and the name of each definition node
    /// the outputs reach.
    fn with_definitions(
        mut self,
        outputs: &[NodeId],
        definitions: &[NamedDefinition],
    ) -> (Dag, HashMap<NodeId, String>) {
        fn operands(node: &Node) -> Option<(bool, &[NodeId])> {
            match node {
                Node::Add(items) => Some((false, items)),
                Node::Mul(items) => Some((true, items)),
                _ => None,
            }
        }
        let mut named: Vec<(NodeId, &str)> = Vec::new();
        for NamedDefinition { name, value, component, .. } in definitions {
            let definition = self.insert(value);
            if *component {
                named.push((definition, name));
                continue;
            }
            let Some((product, wanted)) = operands(&self.nodes[definition]) else { continue };
            let wanted: Vec<NodeId> = wanted.to_vec();
            let reachable = reachable_from(&self.nodes, outputs);
            for id in (0..self.nodes.len()).filter(|&id| reachable[id] && id != definition) {
                let Some((kind, items)) = operands(&self.nodes[id]) else { continue };
                if kind != product || items.len() <= wanted.len() {
                    continue;
                }
                let Some(kept) = crate::definitions::with_operands_replaced(items, &wanted, definition) else {
                    continue;
                };
                self.nodes[id] = if product { Node::Mul(kept) } else { Node::Add(kept) };
            }
            named.push((definition, name));
        }
        // No rebuild here: the node order stays that of the outputs' expressions, so a model
        // none of whose definitions is found gets the same pairs as before (ties go by id).
        let reachable = reachable_from(&self.nodes, outputs);
        let mut names = HashMap::new();
        for (id, name) in named {
            if reachable[id] {
                names.entry(id).or_insert_with(|| name.to_string());
            }
        }
        (self, names)
    }

    /// Sines and cosines of `±a ± b` (two angles) written through the sines and cosines of
    /// `a` and `b`, when that takes fewer transcendental calls than it saves (an n-link chain
    /// has n(n − 1) of them over n angles): `cos(a − b) = cos a cos b + sin a sin b`, three
    /// multiplications and additions instead of a call. Returns the new DAG, the outputs' ids
    /// and, for each rewritten node, the call it stands for (its temporary keeps that name).
    fn with_angle_sums_expanded(self, outputs: &[NodeId]) -> (Dag, Vec<NodeId>, HashMap<NodeId, NodeId>) {
        let reachable = reachable_from(&self.nodes, outputs);
        let signed_symbol = |id: NodeId| -> Option<(bool, NodeId)> {
            match &self.nodes[id] {
                Node::Symbol(_) => Some((false, id)),
                Node::Mul(factors) if factors.len() == 2 => match (&self.nodes[factors[0]], &self.nodes[factors[1]]) {
                    (Node::Number(value), Node::Symbol(_)) if *value == Rational::integer(-1) => {
                        Some((true, factors[1]))
                    }
                    (Node::Symbol(_), Node::Number(value)) if *value == Rational::integer(-1) => {
                        Some((true, factors[0]))
                    }
                    _ => None,
                },
                _ => None,
            }
        };
        // (call, function, (negated, angle) twice) for every reachable sine or cosine of two angles.
        let mut sums = Vec::new();
        for id in (0..self.nodes.len()).filter(|&id| reachable[id]) {
            let Node::Call(function, argument) = &self.nodes[id] else { continue };
            if !matches!(function, Function::Sin | Function::Cos) {
                continue;
            }
            let Node::Add(terms) = &self.nodes[*argument] else { continue };
            if let [first, second] = terms[..] {
                if let (Some(a), Some(b)) = (signed_symbol(first), signed_symbol(second)) {
                    sums.push((id, *function, a, b));
                }
            }
        }
        let angles: BTreeSet<NodeId> = sums.iter().flat_map(|(_, _, (_, a), (_, b))| [*a, *b]).collect();
        let present = |function: Function, angle: NodeId| {
            self.ids.get(&Node::Call(function, angle)).is_some_and(|id| reachable[*id])
        };
        let new_calls = angles
            .iter()
            .map(|&angle| {
                [Function::Sin, Function::Cos].into_iter().filter(|&function| !present(function, angle)).count()
            })
            .sum::<usize>();
        let mut dag = self;
        if new_calls >= sums.len() {
            let (dag, ids, _) = rebuild(&dag.nodes, outputs);
            return (dag, ids, HashMap::new());
        }
        let minus_one = dag.intern(Node::Number(Rational::integer(-1)));
        let mut replacement: HashMap<NodeId, NodeId> = HashMap::new();
        for (call, function, (negate_a, a), (negate_b, b)) in sums {
            let (sin_a, cos_a) = (dag.intern(Node::Call(Function::Sin, a)), dag.intern(Node::Call(Function::Cos, a)));
            let (sin_b, cos_b) = (dag.intern(Node::Call(Function::Sin, b)), dag.intern(Node::Call(Function::Cos, b)));
            let mut product = |negative: bool, factors: [NodeId; 2]| -> NodeId {
                let mut items = Vec::with_capacity(3);
                if negative {
                    items.push(minus_one);
                }
                items.extend(factors);
                dag.intern(Node::Mul(items))
            };
            // cos(±a ± b) = cos a cos b ∓∓ sin a sin b; sin(±a ± b) = ±sin a cos b ± cos a sin b.
            let terms = match function {
                Function::Cos => [product(false, [cos_a, cos_b]), product(negate_a == negate_b, [sin_a, sin_b])],
                _ => [product(negate_a, [sin_a, cos_b]), product(negate_b, [cos_a, sin_b])],
            };
            replacement.insert(call, dag.intern(Node::Add(terms.to_vec())));
        }
        let swap = |id: &mut NodeId| {
            if let Some(new) = replacement.get(id) {
                *id = *new;
            }
        };
        for node in dag.nodes.iter_mut() {
            match node {
                Node::Add(items) | Node::Mul(items) => items.iter_mut().for_each(swap),
                Node::Pow(base, exponent) => {
                    swap(base);
                    swap(exponent);
                }
                Node::Call(_, argument) => swap(argument),
                Node::Number(_) | Node::Symbol(_) => {}
            }
        }
        let mut outputs = outputs.to_vec();
        outputs.iter_mut().for_each(swap);
        // The calls themselves are kept (unreachable) so that their names can be spelled; the
        // rebuild below keeps what the outputs reach, plus the calls, as extra roots.
        let calls: Vec<NodeId> = replacement.keys().copied().collect();
        let roots: Vec<NodeId> = outputs.iter().copied().chain(calls.iter().copied()).collect();
        let (dag, ids, map) = rebuild(&dag.nodes, &roots);
        let aliases = calls.iter().filter_map(|call| Some((map[replacement[call]]?, map[*call]?))).collect();
        (dag, ids[..outputs.len()].to_vec(), aliases)
    }
}

/// Which nodes the outputs reach (ids need not be topological).
fn reachable_from(nodes: &[Node], outputs: &[NodeId]) -> Vec<bool> {
    let mut reachable = vec![false; nodes.len()];
    let mut stack: Vec<NodeId> = outputs.to_vec();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut reachable[id], true) {
            continue;
        }
        stack.extend(nodes[id].children());
    }
    reachable
}

/// A hash-consed, topologically ordered DAG of what `outputs` reach in `nodes`, built by an
/// explicit post-order walk (expressions can be deeper than the stack allows recursion).
fn rebuild(nodes: &[Node], outputs: &[NodeId]) -> (Dag, Vec<NodeId>, Vec<Option<NodeId>>) {
    let mut dag = Dag::default();
    let mut new_id: Vec<Option<NodeId>> = vec![None; nodes.len()];
    for &output in outputs {
        let mut stack: Vec<(NodeId, bool)> = vec![(output, false)];
        while let Some((id, expanded)) = stack.pop() {
            if new_id[id].is_some() {
                continue;
            }
            if !expanded {
                stack.push((id, true));
                stack.extend(
                    nodes[id]
                        .children()
                        .into_iter()
                        .filter(|&child| new_id[child].is_none())
                        .map(|child| (child, false)),
                );
                continue;
            }
            let map = |child: &NodeId| new_id[*child].unwrap_or_default();
            let node = match &nodes[id] {
                Node::Add(items) => Node::Add(items.iter().map(map).collect()),
                Node::Mul(items) => Node::Mul(items.iter().map(map).collect()),
                Node::Pow(base, exponent) => Node::Pow(map(base), map(exponent)),
                Node::Call(function, argument) => Node::Call(*function, map(argument)),
                leaf => leaf.clone(),
            };
            new_id[id] = Some(dag.intern(node));
        }
    }
    let ids = outputs.iter().map(|output| new_id[*output].unwrap_or_default()).collect();
    (dag, ids, new_id)
}

/// The longest spelled-out name of a temporary; longer ones are named by their content hash.
const MAX_SPELLED: usize = 28;

/// The expressions of one generated body in one DAG, with what they share: the outputs' ids,
/// the nodes that stand for another (whose name they take) and the nodes that compute one of
/// the model's definitions.
pub(super) struct Sharing {
    pub(super) dag: Dag,
    pub(super) outputs: Vec<NodeId>,
    /// Nodes that stand for another (unreachable) one, whose name they take: a sine of a
    /// difference computed through products.
    aliases: HashMap<NodeId, NodeId>,
    /// Nodes that compute one of the model's definitions, and its name; or a shared quantity,
    /// bound to a local too, with an empty name (named after its content).
    pub(super) definitions: HashMap<NodeId, String>,
}

impl Sharing {
    /// `outputs` hash-consed, with the model's `definitions` found in them, common pairs shared
    /// and sines and cosines of angle sums expanded where that saves calls.
    ///
    /// `shared` are the values of the [`Symbol::Shared`] quantities the outputs may name (each
    /// in terms of those before it), and `shared_names` the names of those that are the model's
    /// own definitions. Returns the sharing and the operations of the shared quantities used.
    pub(super) fn new(
        outputs: &[&Expr],
        definitions: &[NamedDefinition],
        shared: &[Expr],
        shared_names: &[String],
    ) -> (Sharing, usize) {
        let mut dag = Dag::default();
        let shared_operations = dag.insert_shared(outputs, shared);
        let ids: Vec<NodeId> = outputs.iter().map(|expr| dag.insert(expr)).collect();
        let (dag, mut definitions) = dag.with_definitions(&ids, definitions);
        // Every shared quantity is computed once, into a local: named as the model names it
        // where it is one of the model's definitions, after its content otherwise (the empty
        // name). Inlined where used once, a chain of them would nest as deep as it is long.
        let reachable = reachable_from(&dag.nodes, &ids);
        for (&index, &id) in dag.shared.iter().collect::<BTreeMap<_, _>>() {
            if reachable[id] && !matches!(dag.nodes[id], Node::Number(_) | Node::Symbol(_)) {
                let name = shared_names.get(index).cloned().unwrap_or_default();
                definitions.entry(id).or_insert(name);
            }
        }
        // The definitions' nodes ride along as extra outputs, so that their new ids are known.
        let (named, definitions): (Vec<NodeId>, Vec<String>) =
            definitions.into_iter().collect::<BTreeMap<_, _>>().into_iter().unzip();
        let roots: Vec<NodeId> = ids.iter().chain(&named).copied().collect();
        let (dag, roots) = dag.with_common_pairs(&roots);
        let (dag, roots, aliases) = dag.with_angle_sums_expanded(&roots);
        let (ids, named) = roots.split_at(ids.len());
        let definitions = named.iter().copied().zip(definitions).collect();
        (Sharing { dag, outputs: ids.to_vec(), aliases, definitions }, shared_operations)
    }

    /// A hash of what each node computes (its kind, numbers, the names of its symbols, their
    /// locals in `symbols`, and its children's hashes), independent of where in the DAG it stands.
    pub(super) fn content_hashes(&self, symbols: &BTreeMap<Symbol, Ident>) -> Vec<u64> {
        // FNV-1a: stable across runs and platforms, unlike the standard library's hasher.
        fn mix(hash: u64, bytes: &[u8]) -> u64 {
            bytes.iter().fold(hash, |hash, byte| (hash ^ u64::from(*byte)).wrapping_mul(0x100000001b3))
        }
        let mut hashes: Vec<u64> = Vec::with_capacity(self.dag.nodes.len());
        for node in &self.dag.nodes {
            let start = 0xcbf29ce484222325u64;
            let children =
                |hash: u64, ids: &[NodeId]| ids.iter().fold(hash, |hash, id| mix(hash, &hashes[*id].to_le_bytes()));
            let hash = match node {
                Node::Number(value) => mix(mix(start, b"n"), value.to_string().as_bytes()),
                Node::Symbol(symbol) => {
                    let name = symbols.get(symbol).map_or_else(|| format!("{symbol:?}"), |local| local.to_string());
                    mix(mix(start, b"s"), name.as_bytes())
                }
                Node::Add(items) => children(mix(start, b"+"), items),
                Node::Mul(items) => children(mix(start, b"*"), items),
                Node::Pow(base, exponent) => children(mix(start, b"^"), &[*base, *exponent]),
                Node::Call(function, argument) => children(mix(start, function.name().as_bytes()), &[*argument]),
            };
            hashes.push(hash);
        }
        hashes
    }

    /// The local of a shared temporary, named after what it computes so that an edit of the
    /// model renames only the temporaries it changes: spelled out when short (`m1_plus_m2`,
    /// `cos_theta1_minus_theta2`, `l1_sq`), otherwise `t_` and six hex digits of its content
    /// hash; `_` is appended while the name is taken. `symbols` are the symbols' locals.
    pub(super) fn temporary_name(
        &self,
        id: NodeId,
        hashes: &[u64],
        used: &mut BTreeSet<String>,
        symbols: &BTreeMap<Symbol, Ident>,
    ) -> String {
        let spelled_as = self.aliases.get(&id).copied().unwrap_or(id);
        let mut name = match self.definitions.get(&id).filter(|name| !name.is_empty()) {
            Some(definition) => definition.clone(),
            None => self
                .spelled(spelled_as, 4, symbols)
                .filter(|name| name.len() <= MAX_SPELLED)
                .unwrap_or_else(|| format!("t_{:06x}", hashes[spelled_as] & 0xff_ffff)),
        };
        while used.contains(&name) {
            name.push('_');
        }
        used.insert(name.clone());
        name
    }

    /// A node spelled out in words, for a temporary's name, if it is small (`depth` levels).
    fn spelled(&self, id: NodeId, depth: usize, symbols: &BTreeMap<Symbol, Ident>) -> Option<String> {
        if depth == 0 {
            return None;
        }
        let inner = |child: NodeId| self.spelled(child, depth - 1, symbols);
        if let Some(definition) = self.definitions.get(&id).filter(|name| !name.is_empty()) {
            return Some(definition.clone());
        }
        match &self.dag.nodes[id] {
            Node::Symbol(Symbol::Pi) => Some("pi".into()),
            Node::Symbol(symbol) => {
                symbols.get(symbol).map(|local| local.to_string().trim_start_matches("r#").to_string())
            }
            Node::Number(value) if value.is_integer() && !value.is_negative() => Some(value.to_string()),
            Node::Number(_) => None,
            Node::Call(function, argument) => {
                inner(*argument).map(|argument| format!("{}_{argument}", function.name()))
            }
            Node::Pow(base, exponent) => {
                let base = inner(*base)?;
                match &self.dag.nodes[*exponent] {
                    Node::Number(value) if *value == Rational::integer(2) => Some(format!("{base}_sq")),
                    Node::Number(value) if *value == Rational::integer(-1) => Some(format!("inv_{base}")),
                    Node::Number(value) if value.is_integer() && value.cmp_value(&Rational::integer(2)).is_gt() => {
                        Some(format!("{base}_pow{value}"))
                    }
                    _ => None,
                }
            }
            Node::Mul(factors) if factors.len() <= 3 => {
                // −x is the product of −1 and x.
                let (negative, rest): (Vec<NodeId>, Vec<NodeId>) =
                    factors.iter().partition(|factor| matches!(&self.dag.nodes[**factor], Node::Number(value) if *value == Rational::integer(-1)));
                let words = rest.iter().map(|factor| inner(*factor)).collect::<Option<Vec<_>>>()?.join("_");
                Some(if negative.is_empty() { words } else { format!("minus_{words}") })
            }
            Node::Add(terms) if terms.len() <= 3 => {
                let mut words = String::new();
                for (index, term) in terms.iter().enumerate() {
                    let word = inner(*term)?;
                    match (index, word.strip_prefix("minus_")) {
                        (0, _) => words.push_str(&word),
                        (_, Some(subtracted)) => words.push_str(&format!("_minus_{subtracted}")),
                        (_, None) => words.push_str(&format!("_plus_{word}")),
                    }
                }
                Some(words)
            }
            _ => None,
        }
    }
}
