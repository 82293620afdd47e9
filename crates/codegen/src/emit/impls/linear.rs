//! The impls of a linearisation: `Linearized` about the operating point with the
//! analysis's inherent items (unknowns, groups, coefficients, the analysed and reduced systems,
//! the characteristic polynomial and its factors, the forcing per unit small parameter), or
//! `PeriodicLinearized`, the matrices as functions of time.

use crate::emit::code::{
    array_body, docs, expressions, function_body, index, matrix, point_body, row_major, scalar_body, vector, Names,
};
use crate::emit::dag::OperationCount;
use crate::{Linear, LinearAnalysis, System};
use lagrange_syntax::{Expr, Model, Symbol};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

/// What of the linearisation a generated file holds.
pub(in crate::emit) enum LinearPart<'a> {
    None,
    Constant(&'a Linear, &'a LinearAnalysis),
    Periodic(&'a Linear),
}

/// The impls of what `linear` holds: `Linearized` and the analysis, `PeriodicLinearized` (for
/// a model with a declared period), or none.
pub(in crate::emit) fn linear_impls(
    names: &Names,
    model: &Model,
    linear: LinearPart,
    operations: &mut OperationCount,
) -> TokenStream {
    match (linear, &model.analysis.period) {
        (LinearPart::Constant(linear, analysis), _) => linear_impl(names, model, linear, analysis, operations),
        (LinearPart::Periodic(linear), Some(period)) => periodic_impl(names, model, linear, period, operations),
        _ => quote!(),
    }
}

/// The inherent functions of the analysis: unknowns, groups, coefficients, nondimensional and
/// reduced systems, characteristic polynomial. Every value is written in the parameters.
fn analysis_impl(
    model: &Model,
    plain_names: &Names,
    linear: &Linear,
    analysis: &LinearAnalysis,
    operations: &mut OperationCount,
) -> TokenStream {
    let mut prelude_operations = OperationCount::default();
    let writer = AnalysisWriter::new(model, plain_names, linear, &mut prelude_operations);
    let mut items = writer.named_values(linear, analysis, operations);
    items.extend(writer.systems(analysis, operations));
    items.extend(writer.characteristic_polynomial(analysis, operations));
    items.extend(writer.small_parameter_forcing(analysis, operations));
    *operations += prelude_operations;
    let ty = &plain_names.ty;
    quote!(impl #ty { #(#items)* })
}

/// What the analysis's items are written with. Inside their functions the unknowns and groups
/// are locals, computed first (the prelude), so the results read as they do in the snapshots
/// and share the groups.
struct AnalysisWriter<'a> {
    model: &'a Model,
    /// The names of the other impls, with which the unknowns are written in the parameters.
    plain_names: &'a Names,
    /// The plain names plus the analysis's own symbols, the unknowns and the groups.
    names: Names,
    /// The `let` statements of the unknowns and groups.
    prelude: Vec<TokenStream>,
}

impl<'a> AnalysisWriter<'a> {
    /// The names with the unknowns and groups declared, and the prelude computing them, whose
    /// operations go to `prelude_operations`.
    fn new(
        model: &'a Model,
        plain_names: &'a Names,
        linear: &Linear,
        prelude_operations: &mut OperationCount,
    ) -> AnalysisWriter<'a> {
        let mut names = plain_names.clone();
        for (index, unknown) in model.operating_point.unknowns.iter().enumerate() {
            names.declare(Symbol::Unknown(index), &unknown.name);
        }
        for (index, group) in model.analysis.groups.iter().enumerate() {
            names.declare(Symbol::Group(index), &group.name);
        }
        let values = linear.unknowns.iter().enumerate().map(|(index, value)| (Symbol::Unknown(index), value.clone()));
        let groups = model
            .analysis
            .groups
            .iter()
            .enumerate()
            .map(|(index, group)| (Symbol::Group(index), model.expand(&group.value)));
        let prelude: Vec<TokenStream> = values
            .chain(groups)
            .map(|(symbol, value)| {
                let local = names.symbol(symbol).tokens();
                let (statements, outputs) = expressions(&names, &[value], prelude_operations);
                if statements.is_empty() {
                    quote!(let #local = #(#outputs)*;)
                } else {
                    quote!(let #local = { #(#statements)* #(#outputs)* };)
                }
            })
            .collect();
        AnalysisWriter { model, plain_names, names, prelude }
    }

    /// `body` after the prelude.
    fn with_prelude(&self, body: TokenStream) -> TokenStream {
        let prelude = &self.prelude;
        quote!(#(#prelude)* #body)
    }

    /// An expression as the model writes it, for a constant's text.
    fn shown(&self, expr: &Expr) -> String {
        self.model.display(expr).to_string()
    }

    /// The unknowns, the cyclic coordinates, the groups, the coefficients and the time scale.
    fn named_values(
        &self,
        linear: &Linear,
        analysis: &LinearAnalysis,
        operations: &mut OperationCount,
    ) -> Vec<TokenStream> {
        let (model, names, real) = (self.model, &self.names, quote!(f64));
        let shown = |expr: &Expr| self.shown(expr);
        let mut items = Vec::new();
        let unknown_names = model.operating_point.unknowns.iter().map(|unknown| unknown.name.as_str());
        let solved: Vec<String> = model
            .operating_point
            .unknowns
            .iter()
            .zip(&linear.unknowns)
            .map(|(unknown, value)| format!("`{} = {}`", unknown.name, shown(value)))
            .collect();
        let unknowns_doc = docs(&format!(
            "The operating point's unknowns, solved from the equations of motion: {}.",
            solved.join(", ")
        ));
        let unknown_texts = linear.unknowns.iter().map(shown);
        let (count, values) = (index(model.operating_point.unknowns.len()), index(linear.unknowns.len()));
        let body = array_body(self.plain_names, &linear.unknowns, operations);
        items.push(quote! {
            #unknowns_doc
            pub const UNKNOWNS: [&'static str; #count] = [#(#unknown_names),*];
            /// Their values as the derivation solved them.
            pub const UNKNOWN_EXPRESSIONS: [&'static str; #values] = [#(#unknown_texts),*];
            /// The values of [`Self::UNKNOWNS`].
            pub fn unknowns(&self) -> [#real; #values] { #body }
        });

        let cyclic: Vec<&str> = analysis
            .cyclic
            .iter()
            .filter_map(|&index| model.coordinates.get(index))
            .map(|coordinate| coordinate.name.as_str())
            .collect();
        let count = index(cyclic.len());
        items.push(quote! {
            /// The cyclic coordinates, eliminated in [`Self::reduced_linear`] by their first integrals.
            pub const CYCLIC_COORDINATES: [&'static str; #count] = [#(#cyclic),*];
        });

        let groups = &model.analysis.groups;
        let (group_names, group_texts) =
            (groups.iter().map(|group| group.name.as_str()), groups.iter().map(|group| shown(&group.value)));
        let group_symbols: Vec<Expr> = (0..groups.len()).map(|index| Expr::Symbol(Symbol::Group(index))).collect();
        let (count, body) = (index(groups.len()), self.with_prelude(array_body(names, &group_symbols, operations)));
        items.push(quote! {
            /// The named groups.
            pub const GROUPS: [&'static str; #count] = [#(#group_names),*];
            /// Their definitions.
            pub const GROUP_EXPRESSIONS: [&'static str; #count] = [#(#group_texts),*];
            /// Their values.
            pub fn groups(&self) -> [#real; #count] { #body }
        });

        let coefficients = &model.analysis.coefficients;
        let coefficient_names = coefficients.iter().map(|coefficient| coefficient.name.as_str());
        let coefficient_places = coefficients.iter().map(|coefficient| shown(&coefficient.value));
        let coefficient_texts = analysis.coefficients.iter().map(shown);
        let (count, values, body) = (
            index(coefficients.len()),
            index(analysis.coefficients.len()),
            self.with_prelude(array_body(names, &analysis.coefficients, operations)),
        );
        items.push(quote! {
            /// The named coefficients.
            pub const COEFFICIENTS: [&'static str; #count] = [#(#coefficient_names),*];
            /// Their places in the linear equations, as the model names them.
            pub const COEFFICIENT_PLACES: [&'static str; #count] = [#(#coefficient_places),*];
            /// Their derived values, in the groups.
            pub const COEFFICIENT_EXPRESSIONS: [&'static str; #values] = [#(#coefficient_texts),*];
            /// Their values.
            pub fn coefficients(&self) -> [#real; #values] { #body }
        });

        let time_rate =
            model.analysis.nondimensional.as_ref().map_or(Expr::one(), |form| model.expand(&form.time_rate));
        let body = self.with_prelude(scalar_body(names, &(Expr::one() / time_rate), operations));
        items.push(quote! {
            /// Seconds (model time units) per unit of the analysed time τ.
            pub fn time_scale(&self) -> #real { #body }
        });
        items
    }

    /// The analysed system over all coordinates, and the reduced one with its coordinates.
    fn systems(&self, analysis: &LinearAnalysis, operations: &mut OperationCount) -> Vec<TokenStream> {
        let form = if analysis.nondimensional { "nondimensional" } else { "dimensional" };
        let mut items = vec![self.system_function(
            "analysed_linear",
            format!("`(M, C, K)` of the {form} linear equations over all coordinates, in the analysed time."),
            &analysis.system,
            operations,
        )];
        if let Some(reduced) = &analysis.reduced {
            let doc = format!("`(M, C, K)` of the {form} linear equations with the cyclic coordinates eliminated (their first integrals held at zero).");
            items.push(self.system_function("reduced_linear", doc, reduced, operations));
            let reduced_names: Vec<&str> = reduced
                .coordinates
                .iter()
                .filter_map(|&index| self.model.coordinates.get(index))
                .map(|coordinate| coordinate.name.as_str())
                .collect();
            let count = index(reduced_names.len());
            items.push(quote! {
                /// The coordinates of [`Self::reduced_linear`].
                pub const REDUCED_COORDINATES: [&'static str; #count] = [#(#reduced_names),*];
            });
        }
        items
    }

    /// The function `name` returning a system's `(M, C, K)`.
    fn system_function(
        &self,
        name: &str,
        doc: String,
        system: &System,
        operations: &mut OperationCount,
    ) -> TokenStream {
        let n = system.coordinates.len();
        let flat = |rows: &Vec<Vec<Expr>>| -> Vec<Expr> {
            rows.iter().flatten().map(|entry| self.model.expand(entry)).collect()
        };
        let (mass, damping, stiffness) = (flat(&system.mass), flat(&system.damping), flat(&system.stiffness));
        let blocks = [
            ("mass", n, Some(n), mass.iter().collect()),
            ("damping", n, Some(n), damping.iter().collect()),
            ("stiffness", n, Some(n), stiffness.iter().collect()),
        ];
        let body =
            self.with_prelude(function_body(&self.names, &blocks, quote!((mass, damping, stiffness)), operations));
        let (name, doc, ty) = (Ident::new(name, Span::call_site()), docs(&doc), matrix(n, n));
        quote! {
            #doc
            pub fn #name(&self) -> (#ty, #ty, #ty) { #body }
        }
    }

    /// The characteristic polynomial's coefficients, and its factors where it has several.
    fn characteristic_polynomial(
        &self,
        analysis: &LinearAnalysis,
        operations: &mut OperationCount,
    ) -> Vec<TokenStream> {
        let (names, real) = (&self.names, quote!(f64));
        let shown = |expr: &Expr| self.shown(expr);
        let mut items = Vec::new();
        if !analysis.characteristic_polynomial.is_empty() {
            let texts = analysis.characteristic_polynomial.iter().map(shown);
            let powers = (0..analysis.characteristic_polynomial.len()).map(|power| format!("lambda^{power}"));
            let doc = docs(&format!(
                "The coefficients of `det(Mλ² + Cλ + K) / λ^{}` of [`Self::analysed_linear`] (the zero roots of the cyclic coordinates removed), ascending in λ, in the groups.",
                2 * analysis.cyclic.len()
            ));
            let (count, body) = (
                index(analysis.characteristic_polynomial.len()),
                self.with_prelude(array_body(names, &analysis.characteristic_polynomial, operations)),
            );
            items.push(quote! {
                #doc
                pub const CHARACTERISTIC_POLYNOMIAL: [&'static str; #count] = [#(#texts),*];
                /// The powers of λ they multiply.
                pub const CHARACTERISTIC_POWERS: [&'static str; #count] = [#(#powers),*];
                /// Their values, ascending in λ.
                pub fn characteristic_polynomial(&self) -> [#real; #count] { #body }
            });
        }

        let factors = &analysis.characteristic_factors;
        if factors.len() > 1 {
            let text = |factor: &Vec<Expr>| {
                factor
                    .iter()
                    .enumerate()
                    .map(|(power, coefficient)| format!("({})*λ^{power}", shown(coefficient)))
                    .collect::<Vec<_>>()
                    .join(" + ")
            };
            let texts = factors.iter().map(text);
            let types = factors.iter().map(|factor| index(factor.len()));
            let all: Vec<Expr> = factors.iter().flatten().cloned().collect();
            let (statements, outputs) = expressions(names, &all, operations);
            let mut outputs = outputs.into_iter();
            let arrays: Vec<TokenStream> = factors
                .iter()
                .map(|factor| outputs.by_ref().take(factor.len()).collect::<Vec<_>>())
                .map(|entries| quote!([#(#entries),*]))
                .collect();
            let (count, body) = (index(factors.len()), self.with_prelude(quote!(#(#statements)* (#(#arrays),*))));
            items.push(quote! {
                /// The factors of [`Self::CHARACTERISTIC_POLYNOMIAL`] over the rationals, as polynomials in λ.
                pub const CHARACTERISTIC_FACTORS: [&'static str; #count] = [#(#texts),*];
                /// Their coefficients, ascending in λ, lowest degree first; their product is [`Self::characteristic_polynomial`].
                pub fn characteristic_factors(&self) -> (#([#real; #types]),*) { #body }
            });
        }
        items
    }

    /// The forcing per unit small parameter, if the model has one.
    fn small_parameter_forcing(
        &self,
        analysis: &LinearAnalysis,
        operations: &mut OperationCount,
    ) -> Option<TokenStream> {
        let model = self.model;
        let (cosine, sine) = analysis.forcing.as_ref()?;
        let n = cosine.len();
        let small = model
            .analysis
            .small_parameter
            .and_then(|index| model.parameters.get(index))
            .map_or("", |parameter| parameter.name.as_str());
        let variable =
            if model.independent.is_some() { model.symbol_name(Symbol::Independent) } else { "t".to_string() };
        let doc = docs(&format!(
            "The forcing of [`Self::analysed_linear`] per unit `{small}`, first order in `{small}` with the matrices at `{small} = 0`: `M q'' + C q' + K q = {small} (cosine cos {variable} + sine sin {variable})`. Returns `(cosine, sine)`."
        ));
        let blocks = [("cosine", n, None, cosine.iter().collect()), ("sine", n, None, sine.iter().collect())];
        let (body, ty) =
            (self.with_prelude(function_body(&self.names, &blocks, quote!((cosine, sine)), operations)), vector(n));
        Some(quote! {
            #doc
            pub fn small_parameter_forcing(&self) -> (#ty, #ty) { #body }
        })
    }
}

/// The linearisation with the operating point's unknowns written out in the parameters.
fn resolved(linear: &Linear) -> Linear {
    // The operating point's unknowns are written out in the parameters.
    let resolve = |expr: &Expr| -> Expr {
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Unknown(index) => linear.unknowns.get(index).cloned().unwrap_or(Expr::Symbol(symbol)),
            other => Expr::Symbol(other),
        })
    };
    let resolve_matrix = |rows: &Vec<Vec<Expr>>| -> Vec<Vec<Expr>> {
        rows.iter().map(|row| row.iter().map(resolve).collect()).collect()
    };
    Linear {
        operating_point: lagrange_syntax::OperatingPoint {
            coordinates: linear.operating_point.coordinates.iter().map(resolve).collect(),
            ..linear.operating_point.clone()
        },
        unknowns: linear.unknowns.clone(),
        forcing: linear.forcing.clone(),
        residual: linear.residual.iter().map(resolve).collect(),
        mass: resolve_matrix(&linear.mass),
        damping: resolve_matrix(&linear.damping),
        stiffness: resolve_matrix(&linear.stiffness),
        input: resolve_matrix(&linear.input),
    }
}

/// The `Linearized` impl and the analysis of a model with an operating point.
fn linear_impl(
    names: &Names,
    model: &Model,
    linear: &Linear,
    analysis: &LinearAnalysis,
    operations: &mut OperationCount,
) -> TokenStream {
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let linear = &resolved(linear);
    let point = &linear.operating_point;
    let operating_point =
        point_body(names, &point.coordinates, &point.rates, &point.inputs, quote!((q, q_dot, u)), operations);
    let [linear_mass, linear_damping, linear_stiffness, linear_input] = linear_matrix_bodies(names, linear, operations);
    let analysis_code =
        if analysis.is_trivial(model) { quote!() } else { analysis_impl(model, names, linear, analysis, operations) };
    let (ty, state, input, square, input_matrix) = (&names.ty, vector(nq), vector(nu), matrix(nq, nq), matrix(nq, nu));
    let (nq, nx, nu) = (index(nq), index(2 * nq), index(nu));
    quote! {
        impl ::lagrange_runtime::traits::Linearized<#nq, #nx, #nu> for #ty {
            fn operating_point(&self) -> (#state, #state, #input) { #operating_point }
            fn linear_mass(&self) -> #square { #linear_mass }
            fn linear_damping(&self) -> #square { #linear_damping }
            fn linear_stiffness(&self) -> #square { #linear_stiffness }
            fn linear_input(&self) -> #input_matrix { #linear_input }
        }
        #analysis_code
    }
}

/// The bodies of the four functions returning `M₀`, `C₀`, `K₀` and `B₀` (constant or of time).
fn linear_matrix_bodies(names: &Names, linear: &Linear, operations: &mut OperationCount) -> [TokenStream; 4] {
    let nq = linear.mass.len();
    let nu = linear.input.first().map_or(0, Vec::len);
    let mut block = |name: &str, rows: &Vec<Vec<Expr>>, columns: usize| {
        let (entries, result) = (row_major(rows), Ident::new(name, Span::call_site()));
        function_body(names, &[(name, nq, Some(columns), entries.iter().collect())], quote!(#result), operations)
    };
    [
        block("mass", &linear.mass, nq),
        block("damping", &linear.damping, nq),
        block("stiffness", &linear.stiffness, nq),
        block("input", &linear.input, nu),
    ]
}

/// The `PeriodicLinearized` impl of a model with a declared period: the linear matrices as
/// functions of time (or of the independent variable).
fn periodic_impl(
    names: &Names,
    model: &Model,
    linear: &Linear,
    period: &Expr,
    operations: &mut OperationCount,
) -> TokenStream {
    let linear = &resolved(linear);
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let point = &linear.operating_point;
    let operating_point =
        point_body(names, &point.coordinates, &point.rates, &point.inputs, quote!((q, q_dot, u)), operations);
    let period = scalar_body(names, &model.expand(period), operations);
    let [mass, damping, stiffness, input] = linear_matrix_bodies(names, linear, operations);
    let residual: Vec<Expr> = (0..nq).map(|i| linear.residual.get(i).cloned().unwrap_or_else(Expr::zero)).collect();
    let forcing =
        function_body(names, &[("forcing", nq, None, residual.iter().collect())], quote!(forcing), operations);
    let (ty, real, state, input_vector, square, input_matrix) =
        (&names.ty, quote!(f64), vector(nq), vector(nu), matrix(nq, nq), matrix(nq, nu));
    let (nq, nx, nu) = (index(nq), index(2 * nq), index(nu));
    quote! {
        impl ::lagrange_runtime::traits::PeriodicLinearized<#nq, #nx, #nu> for #ty {
            fn period(&self) -> #real { #period }
            fn operating_point(&self) -> (#state, #state, #input_vector) { #operating_point }
            fn linear_mass_at(&self, t: #real) -> #square { #mass }
            fn linear_damping_at(&self, t: #real) -> #square { #damping }
            fn linear_stiffness_at(&self, t: #real) -> #square { #stiffness }
            fn linear_input_at(&self, t: #real) -> #input_matrix { #input }
            fn linear_forcing_at(&self, t: #real) -> #state { #forcing }
        }
    }
}
