//! The bridge between the model IR and Symbolica: expressions go in as text in Symbolica's
//! input syntax over mangled symbol names, and come back by parsing Symbolica's printed form.
//!
//! Mangled names (`q0`, `v0`, `p0`, `u0`) keep user names from colliding with Symbolica's
//! built-in functions and constants. Terms and factors are sorted on the way back, so the
//! result does not depend on Symbolica's internal symbol order.

use crate::DerivationError;
use lagrange_syntax::{Expr, Function, Rational, Symbol};
use symbolica::atom::Atom;

/// The Symbolica name of a model symbol.
pub fn symbol_name(symbol: Symbol) -> String {
    match symbol {
        Symbol::Coordinate(i) => format!("q{i}"),
        Symbol::Rate(i) => format!("v{i}"),
        Symbol::Parameter(i) => format!("p{i}"),
        Symbol::Input(i) => format!("u{i}"),
        Symbol::Definition(i) => format!("d{i}"),
        Symbol::Time => "t".into(),
        Symbol::Pi => "cpi".into(),
        Symbol::Unknown(i) => format!("e{i}"),
        Symbol::Group(i) => format!("g{i}"),
        Symbol::Coefficient(i) => format!("a{i}"),
        // Entries are replaced by their values before anything reaches the CAS.
        Symbol::Entry(matrix, row, column) => format!("{}_{row}_{column}", matrix.name()),
        Symbol::Independent => "cnu".into(),
    }
}

fn symbol_from_name(name: &str) -> Option<Symbol> {
    let name = name.rsplit("::").next().unwrap_or(name);
    if name == "t" {
        return Some(Symbol::Time);
    }
    if name == "cpi" {
        return Some(Symbol::Pi);
    }
    if name == "cnu" {
        return Some(Symbol::Independent);
    }
    let (prefix, digits) = name.split_at(1.min(name.len()));
    let index: usize = digits.parse().ok()?;
    match prefix {
        "q" => Some(Symbol::Coordinate(index)),
        "v" => Some(Symbol::Rate(index)),
        "p" => Some(Symbol::Parameter(index)),
        "u" => Some(Symbol::Input(index)),
        "d" => Some(Symbol::Definition(index)),
        "e" => Some(Symbol::Unknown(index)),
        "g" => Some(Symbol::Group(index)),
        "a" => Some(Symbol::Coefficient(index)),
        _ => None,
    }
}

/// The Symbolica input text of an expression.
pub fn to_text(expr: &Expr) -> String {
    match expr {
        Expr::Number(value) => format!("({value})"),
        Expr::Symbol(symbol) => symbol_name(*symbol),
        Expr::Add(terms) => format!("({})", terms.iter().map(to_text).collect::<Vec<_>>().join("+")),
        Expr::Mul(factors) => format!("({})", factors.iter().map(to_text).collect::<Vec<_>>().join("*")),
        Expr::Pow(base, exponent) => format!("({})^({})", to_text(base), to_text(exponent)),
        Expr::Call(Function::Tan, argument) => format!("(sin({0})/cos({0}))", to_text(argument)),
        Expr::Call(Function::Ln, argument) => format!("log({})", to_text(argument)),
        Expr::Call(function, argument) => format!("{}({})", function.name(), to_text(argument)),
    }
}

/// Registers the mangled names with Symbolica in one fixed order before it sees any other.
/// Symbolica orders symbols by registration, and the normal forms of `together`, `cancel` and
/// `factor` follow that order; registered on first use, a model's generated code would depend on
/// which models the process derived before it.
pub fn register_symbols() {
    static REGISTERED: std::sync::Once = std::sync::Once::new();
    REGISTERED.call_once(|| {
        let fixed = ["t", "cpi", "cnu", "lam", "lagrange_deformation_scale"].map(String::from);
        let indexed = ["p", "q", "v", "u", "e", "g", "a", "d", "staged"]
            .into_iter()
            .flat_map(|prefix| (0..SYMBOLS_PER_KIND).map(move |index| format!("{prefix}{index}")));
        for name in fixed.into_iter().chain(indexed) {
            symbolica::symbol!(&name);
        }
    });
}

/// How many symbols of each kind [`register_symbols`] registers: more than any model of the
/// workspace has (a larger model's extra symbols follow in order of first use).
const SYMBOLS_PER_KIND: usize = 64;

/// The Symbolica atom of an expression.
pub fn to_atom(expr: &Expr) -> Result<Atom, DerivationError> {
    register_symbols();
    let text = to_text(expr);
    symbolica::try_parse!(&text).map_err(|error| DerivationError::Unsupported(format!("Symbolica rejected `{text}`: {error}")))
}

/// The expression of a Symbolica atom, in canonical (sorted) order.
pub fn from_atom(atom: &Atom) -> Result<Expr, DerivationError> {
    let text = atom.to_plain_string();
    let mut parser = Parser { tokens: tokenize(&text)?, position: 0, text: &text };
    let expr = parser.sum()?;
    if parser.position != parser.tokens.len() {
        return Err(parser.error("trailing input"));
    }
    Ok(canonical(expr))
}

/// Sorts the operands of sums and products recursively, numbers first.
pub fn canonical(expr: Expr) -> Expr {
    match expr {
        Expr::Add(terms) => {
            let mut terms: Vec<Expr> = terms.into_iter().map(canonical).collect();
            terms.sort_by_cached_key(sort_key);
            Expr::sum(terms)
        }
        Expr::Mul(factors) => {
            let mut factors: Vec<Expr> = factors.into_iter().map(canonical).collect();
            factors.sort_by_cached_key(sort_key);
            Expr::product(factors)
        }
        Expr::Pow(base, exponent) => canonical(*base).pow(canonical(*exponent)),
        Expr::Call(function, argument) => canonical(*argument).call(function),
        other => other,
    }
}

/// Numbers first, then by printed form (stable, and readable in snapshots).
fn sort_key(expr: &Expr) -> (u8, String) {
    (if matches!(expr, Expr::Number(_)) { 0 } else { 1 }, expr.to_string())
}

pub fn is_zero(atom: &Atom) -> bool {
    atom.is_zero()
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(i128),
    Name(String),
    Operator(char),
}

fn tokenize(text: &str) -> Result<Vec<Token>, DerivationError> {
    let characters: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut index = 0;
    while index < characters.len() {
        let character = characters[index];
        if character.is_whitespace() {
            index += 1;
        } else if character.is_ascii_digit() {
            let start = index;
            while index < characters.len() && characters[index].is_ascii_digit() {
                index += 1;
            }
            let digits: String = characters[start..index].iter().collect();
            let value = digits.parse().map_err(|_| DerivationError::Unsupported(format!("number `{digits}` does not fit in 128 bits")))?;
            tokens.push(Token::Number(value));
        } else if character.is_alphabetic() || character == '_' {
            let start = index;
            while index < characters.len() && (characters[index].is_alphanumeric() || characters[index] == '_' || (characters[index] == ':' && characters.get(index + 1) == Some(&':'))) {
                index += if characters[index] == ':' { 2 } else { 1 };
            }
            tokens.push(Token::Name(characters[start..index].iter().collect()));
        } else if "+-*/^(),".contains(character) {
            tokens.push(Token::Operator(character));
            index += 1;
        } else {
            return Err(DerivationError::Unsupported(format!("unexpected `{character}` in Symbolica output `{text}`")));
        }
    }
    Ok(tokens)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    position: usize,
    text: &'a str,
}

impl Parser<'_> {
    fn error(&self, what: &str) -> DerivationError {
        DerivationError::Unsupported(format!("{what} at token {} of Symbolica output `{}`", self.position, self.text))
    }

    fn peek_operator(&self, operator: char) -> bool {
        self.tokens.get(self.position) == Some(&Token::Operator(operator))
    }

    fn sum(&mut self) -> Result<Expr, DerivationError> {
        let mut terms = vec![self.product()?];
        loop {
            if self.peek_operator('+') {
                self.position += 1;
                terms.push(self.product()?);
            } else if self.peek_operator('-') {
                self.position += 1;
                terms.push(-self.product()?);
            } else {
                return Ok(Expr::sum(terms));
            }
        }
    }

    fn product(&mut self) -> Result<Expr, DerivationError> {
        let mut factors = vec![self.unary()?];
        loop {
            if self.peek_operator('*') {
                self.position += 1;
                factors.push(self.unary()?);
            } else if self.peek_operator('/') {
                self.position += 1;
                let divisor = self.unary()?;
                factors.push(match divisor {
                    Expr::Number(value) => Expr::Number(Rational::ONE.checked_div(value).ok_or_else(|| self.error("division by zero"))?),
                    other => other.powi(-1),
                });
            } else {
                return Ok(Expr::product(factors));
            }
        }
    }

    fn unary(&mut self) -> Result<Expr, DerivationError> {
        if self.peek_operator('-') {
            self.position += 1;
            return Ok(match self.unary()? {
                Expr::Number(value) => Expr::Number(Rational::new(-value.numerator(), value.denominator()).unwrap_or(value)),
                other => -other,
            });
        }
        self.power()
    }

    fn power(&mut self) -> Result<Expr, DerivationError> {
        let base = self.primary()?;
        if self.peek_operator('^') {
            self.position += 1;
            let exponent = self.unary()?;
            return Ok(Expr::Pow(Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Expr, DerivationError> {
        let token = self.tokens.get(self.position).cloned().ok_or_else(|| self.error("unexpected end"))?;
        self.position += 1;
        match token {
            Token::Number(value) => Ok(Expr::integer(value)),
            Token::Operator('(') => {
                let inner = self.sum()?;
                if !self.peek_operator(')') {
                    return Err(self.error("expected `)`"));
                }
                self.position += 1;
                Ok(inner)
            }
            Token::Name(name) if self.peek_operator('(') => {
                self.position += 1;
                let argument = self.sum()?;
                if !self.peek_operator(')') {
                    return Err(self.error("expected `)` after a function argument"));
                }
                self.position += 1;
                let bare = name.rsplit("::").next().unwrap_or(&name);
                let function = match bare {
                    "sin" => Function::Sin,
                    "cos" => Function::Cos,
                    "exp" => Function::Exp,
                    "log" => Function::Ln,
                    _ => return Err(self.error(&format!("unsupported function `{name}`"))),
                };
                Ok(argument.call(function))
            }
            Token::Name(name) => symbol_from_name(&name).map(Expr::Symbol).ok_or_else(|| self.error(&format!("unknown symbol `{name}`"))),
            Token::Operator(operator) => Err(self.error(&format!("unexpected `{operator}`"))),
        }
    }
}
