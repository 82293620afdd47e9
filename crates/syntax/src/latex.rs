//! LaTeX of expressions, for papers and reports: fractions as `\frac`, products by
//! juxtaposition, Greek names as Greek letters, trailing digits and `_parts` as subscripts, rates
//! as dots.

use crate::expr::{Expr, Function, Rational, Symbol};
use crate::model::Model;
use num_bigint::BigInt;
use num_traits::One;

const GREEK: [&str; 40] = [
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "vartheta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "varpi",
    "rho",
    "varrho",
    "sigma",
    "varsigma",
    "tau",
    "upsilon",
    "phi",
    "varphi",
    "chi",
    "psi",
    "omega",
    "Gamma",
    "Delta",
    "Theta",
    "Lambda",
    "Xi",
    "Pi",
    "Sigma",
    "Upsilon",
    "Phi",
    "Psi",
    "Omega",
];

/// One part of a name: a Greek letter, a single letter, or upright text.
fn part(text: &str) -> String {
    if GREEK.contains(&text) {
        format!("\\{text}")
    } else if text.chars().count() == 1 || text.chars().all(|c| c.is_ascii_digit()) {
        text.to_string()
    } else {
        format!("\\mathrm{{{}}}", text.replace('_', "\\_"))
    }
}

/// The LaTeX of an identifier: `theta1` is `\theta_{1}`, `l_eq` is `l_{\mathrm{eq}}`, `m_1_2` is
/// `m_{1,2}`, `b_over_a` is `b_{\mathrm{over},a}`.
pub fn latex_name(name: &str) -> String {
    let name = name.strip_prefix("r#").unwrap_or(name);
    let (base, subscripts): (&str, Vec<&str>) = match name.split_once('_') {
        Some((base, rest)) if !base.is_empty() && !rest.is_empty() => {
            (base, rest.split('_').filter(|part| !part.is_empty()).collect())
        }
        _ => {
            // Trailing digits are a subscript: `theta12`.
            let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            if digits > 0 && digits < name.len() {
                (&name[..name.len() - digits], vec![&name[name.len() - digits..]])
            } else {
                (name, Vec::new())
            }
        }
    };
    let mut out = part(base);
    if !subscripts.is_empty() {
        let parts: Vec<String> = subscripts.iter().map(|subscript| part(subscript)).collect();
        out.push_str(&format!("_{{{}}}", parts.join(",")));
    }
    out
}

#[derive(Clone, Copy, PartialEq, PartialOrd)]
enum Precedence {
    Sum,
    Product,
    Power,
    Atom,
}

/// The LaTeX of `expr`, `name(symbol)` giving each symbol's LaTeX.
pub fn latex(expr: &Expr, name: &dyn Fn(Symbol) -> String) -> String {
    let mut out = String::new();
    write(expr, name, Precedence::Sum, &mut out);
    out
}

fn rational(value: &Rational) -> String {
    if value.is_integer() {
        value.to_string()
    } else {
        let sign = if value.is_negative() { "-" } else { "" };
        format!("{sign}\\frac{{{}}}{{{}}}", value.abs().numerator(), value.denominator())
    }
}

fn function_name(function: Function) -> &'static str {
    match function {
        Function::Sin => "\\sin",
        Function::Cos => "\\cos",
        Function::Tan => "\\tan",
        Function::Exp => "\\exp",
        Function::Ln => "\\ln",
    }
}

/// The numeric coefficient of a term and the rest.
fn split(term: &Expr) -> (Rational, Vec<Expr>) {
    match term {
        Expr::Number(value) => (value.clone(), Vec::new()),
        Expr::Mul(factors) => match factors.split_first() {
            Some((Expr::Number(value), rest)) => (value.clone(), rest.to_vec()),
            _ => (Rational::ONE, factors.clone()),
        },
        other => (Rational::ONE, vec![other.clone()]),
    }
}

fn negative_power(factor: &Expr) -> Option<Expr> {
    match factor {
        Expr::Pow(base, exponent) => match &**exponent {
            Expr::Number(power) if power.is_negative() => {
                let positive = power.neg();
                Some(if positive == Rational::ONE {
                    (**base).clone()
                } else {
                    Expr::Pow(base.clone(), Box::new(Expr::Number(positive)))
                })
            }
            _ => None,
        },
        _ => None,
    }
}

/// A product of a coefficient and factors: `\frac{3 m}{2 l}` or `3 m l`.
fn product(coefficient: Rational, factors: &[Expr], name: &dyn Fn(Symbol) -> String, out: &mut String) {
    let (mut numerator, mut denominator) = (Vec::new(), Vec::new());
    for factor in factors {
        match negative_power(factor) {
            Some(positive) => denominator.push(positive),
            None => numerator.push(factor.clone()),
        }
    }
    let joined = |factors: &[Expr], leading: Option<BigInt>| -> String {
        let mut parts: Vec<String> = leading
            .filter(|value| !value.is_one() || factors.is_empty())
            .map(|value| value.to_string())
            .into_iter()
            .collect();
        for factor in factors {
            let mut text = String::new();
            write(factor, name, Precedence::Power, &mut text);
            parts.push(text);
        }
        parts.join(" \\, ")
    };
    let (top, bottom) = (coefficient.abs().numerator(), coefficient.denominator());
    if coefficient.is_negative() {
        out.push('-');
    }
    if denominator.is_empty() && bottom.is_one() {
        out.push_str(&joined(&numerator, Some(top)));
    } else {
        out.push_str(&format!("\\frac{{{}}}{{{}}}", joined(&numerator, Some(top)), joined(&denominator, Some(bottom))));
    }
}

fn write(expr: &Expr, name: &dyn Fn(Symbol) -> String, context: Precedence, out: &mut String) {
    let own = match expr {
        Expr::Add(_) => Precedence::Sum,
        Expr::Mul(_) => Precedence::Product,
        Expr::Number(value) if value.is_negative() => Precedence::Sum,
        Expr::Pow(..) => Precedence::Power,
        _ => Precedence::Atom,
    };
    let parenthesise = own < context;
    if parenthesise {
        out.push_str("\\left(");
    }
    match expr {
        Expr::Number(value) => out.push_str(&rational(value)),
        Expr::Symbol(symbol) => out.push_str(&name(*symbol)),
        Expr::Add(terms) => {
            for (index, term) in terms.iter().enumerate() {
                let (coefficient, rest) = split(term);
                let negative = coefficient.is_negative();
                if index > 0 {
                    out.push_str(if negative { " - " } else { " + " });
                } else if negative {
                    out.push('-');
                }
                let magnitude = coefficient.abs();
                product(magnitude, &rest, name, out);
            }
        }
        Expr::Mul(factors) => {
            let (coefficient, rest) = split(expr);
            let _ = factors;
            product(coefficient, &rest, name, out);
        }
        Expr::Pow(base, exponent) => {
            let half = Rational::new(1, 2).unwrap_or(Rational::ONE);
            match (&**base, &**exponent) {
                (_, Expr::Number(power)) if *power == half => {
                    out.push_str("\\sqrt{");
                    write(base, name, Precedence::Sum, out);
                    out.push('}');
                }
                (_, Expr::Number(power)) if power.is_negative() => {
                    product(Rational::ONE, std::slice::from_ref(expr), name, out)
                }
                (Expr::Call(function, argument), Expr::Number(power))
                    if power.is_integer() && *function != Function::Exp =>
                {
                    out.push_str(&format!("{}^{{{}}}", function_name(*function), power));
                    call_argument(argument, name, out);
                }
                _ => {
                    write(base, name, Precedence::Atom, out);
                    out.push_str("^{");
                    write(exponent, name, Precedence::Sum, out);
                    out.push('}');
                }
            }
        }
        Expr::Call(Function::Exp, argument) => {
            out.push_str("e^{");
            write(argument, name, Precedence::Sum, out);
            out.push('}');
        }
        Expr::Call(function, argument) => {
            out.push_str(function_name(*function));
            call_argument(argument, name, out);
        }
    }
    if parenthesise {
        out.push_str("\\right)");
    }
}

/// A function's argument: `\sin\theta` for a symbol, `\sin\left(\theta_{1} - \theta_{2}\right)`
/// otherwise.
fn call_argument(argument: &Expr, name: &dyn Fn(Symbol) -> String, out: &mut String) {
    if let Expr::Symbol(symbol) = argument {
        out.push(' ');
        out.push_str(&name(*symbol));
    } else {
        out.push_str("\\left(");
        write(argument, name, Precedence::Sum, out);
        out.push_str("\\right)");
    }
}

impl Model {
    /// The LaTeX of one of this model's symbols: `\dot{\theta}_{1}` for the rate of `theta1`.
    pub fn latex_symbol(&self, symbol: Symbol) -> String {
        match symbol {
            Symbol::Rate(i) => {
                let coordinate = latex_name(&self.coordinates[i].name);
                // The dot goes on the base, before a subscript.
                match coordinate.split_once("_{") {
                    Some((base, subscript)) => format!("\\dot{{{base}}}_{{{subscript}"),
                    None => format!("\\dot{{{coordinate}}}"),
                }
            }
            Symbol::Time => "t".into(),
            Symbol::Pi => "\\pi".into(),
            Symbol::Entry(matrix, row, column) => {
                let letter = match matrix {
                    crate::Matrix::Mass => "M",
                    crate::Matrix::Damping => "C",
                    crate::Matrix::Stiffness => "K",
                };
                format!(
                    "{letter}_{{{},{}}}",
                    latex_name(&self.coordinates[row].name),
                    latex_name(&self.coordinates[column].name)
                )
            }
            other => latex_name(&self.symbol_name(other)),
        }
    }

    /// The LaTeX of an expression of this model, in its own names.
    pub fn latex(&self, expr: &Expr) -> String {
        latex(expr, &|symbol| self.latex_symbol(symbol))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_letters_and_subscripts() {
        assert_eq!(latex_name("theta1"), "\\theta_{1}");
        assert_eq!(latex_name("l_eq"), "l_{\\mathrm{eq}}");
        assert_eq!(latex_name("m"), "m");
        assert_eq!(latex_name("Omega"), "\\Omega");
        assert_eq!(latex_name("b_over_a"), "b_{\\mathrm{over},a}");
        assert_eq!(latex_name("torque"), "\\mathrm{torque}");
        assert_eq!(latex_name("r#type"), "\\mathrm{type}");
    }

    #[test]
    fn fractions_products_powers_and_functions() {
        let x = Expr::Symbol(Symbol::Parameter(0));
        let y = Expr::Symbol(Symbol::Parameter(1));
        let name = |symbol: Symbol| match symbol {
            Symbol::Parameter(0) => "x".to_string(),
            _ => "y".to_string(),
        };
        let half = Expr::Number(Rational::new(1, 2).unwrap_or(Rational::ONE));
        assert_eq!(latex(&(half.clone() * x.clone() * y.clone()), &name), "\\frac{x \\, y}{2}");
        let quotient = x.clone() * y.clone().pow(Expr::integer(-2));
        assert_eq!(latex(&quotient, &name), "\\frac{x}{y^{2}}");
        let sine_squared = Expr::Call(Function::Sin, Box::new(x.clone())).pow(Expr::integer(2));
        assert_eq!(latex(&sine_squared, &name), "\\sin^{2} x");
        let difference = Expr::Call(Function::Cos, Box::new(x.clone() - y.clone()));
        assert_eq!(latex(&difference, &name), "\\cos\\left(x - y\\right)");
        assert_eq!(latex(&(x.clone() - y.clone() * Expr::integer(3)), &name), "x - 3 \\, y");
        assert_eq!(latex(&(x.clone() + y.clone()).pow(half), &name), "\\sqrt{x + y}");
        assert!(latex(&((x.clone() + y.clone()) * x.clone()), &name).contains("\\left(x + y\\right)"));
    }
}
