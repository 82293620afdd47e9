//! Readable text of derived equations, for snapshots and reports.

use crate::{Equations, Linear};
use lagrange_syntax::{Expr, Model};
use std::fmt::Write;

fn matrix(out: &mut String, model: &Model, title: &str, rows: &[Vec<Expr>], columns: &[String]) {
    let _ = writeln!(out, "{title}:");
    for (row, coordinate) in rows.iter().zip(&model.coordinates) {
        for (entry, column) in row.iter().zip(columns) {
            if !entry.is_zero() {
                let _ = writeln!(out, "  [{}, {column}] = {}", coordinate.name, model.display(entry));
            }
        }
    }
}

fn names(list: &[lagrange_syntax::Declaration]) -> Vec<String> {
    list.iter().map(|declaration| declaration.name.clone()).collect()
}

/// `M` entry by entry and `f` per coordinate, zeros omitted, in the model's names.
pub fn equations_text(model: &Model, equations: &Equations) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "M(q) q'' = f(q, q', t, u)");
    matrix(&mut out, model, "mass matrix M", &equations.mass_matrix, &names(&model.coordinates));
    let _ = writeln!(out, "forcing f:");
    for (force, coordinate) in equations.forcing.iter().zip(&model.coordinates) {
        let _ = writeln!(out, "  [{}] = {}", coordinate.name, model.display(force));
    }
    out
}

/// `q₀, q̇₀, u₀` and `M₀, C₀, K₀, B₀`, zeros omitted.
pub fn linear_text(model: &Model, linear: &Linear) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "M0 dq'' + C0 dq' + K0 dq = B0 du");
    let _ = writeln!(out, "operating point:");
    for ((coordinate, value), rate) in model.coordinates.iter().zip(&linear.operating_point.coordinates).zip(&linear.operating_point.rates) {
        let _ = writeln!(out, "  {} = {}, {}' = {}", coordinate.name, model.display(value), coordinate.name, model.display(rate));
    }
    for (input, value) in model.inputs.iter().zip(&linear.operating_point.inputs) {
        let _ = writeln!(out, "  {} = {}", input.name, model.display(value));
    }
    let coordinates = names(&model.coordinates);
    matrix(&mut out, model, "M0", &linear.mass, &coordinates);
    matrix(&mut out, model, "C0", &linear.damping, &coordinates);
    matrix(&mut out, model, "K0", &linear.stiffness, &coordinates);
    matrix(&mut out, model, "B0", &linear.input, &names(&model.inputs));
    out
}
