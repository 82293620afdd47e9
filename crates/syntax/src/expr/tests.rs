//! Unit tests of the expressions' own measures.

use super::{Expr, Function, Rational, Symbol};

fn x() -> Expr {
    Expr::symbol(Symbol::Coordinate(0))
}

fn p(index: usize) -> Expr {
    Expr::symbol(Symbol::Parameter(index))
}

#[test]
fn operations_count_each_occurrence_and_a_minus_one_is_free() {
    assert_eq!(x().operations(), 0);
    assert_eq!(Expr::integer(3).operations(), 0);
    // a − b c: the product's −1 makes the sum subtract, so one multiplication and one
    // subtraction.
    let difference = Expr::Add(vec![p(0), Expr::Mul(vec![Expr::integer(-1), p(1), p(2)])]);
    assert_eq!(difference.operations(), 2);
    // Another number is a factor like any other.
    assert_eq!(Expr::Mul(vec![Expr::integer(2), p(1)]).operations(), 1);
    // sin(x)² + sin(x)²: nothing is shared in a tree.
    let square = Expr::Pow(
        Box::new(x().call(Function::Sin)),
        Box::new(Expr::integer(2)),
    );
    assert_eq!(Expr::Add(vec![square.clone(), square]).operations(), 5);
    let half = Expr::Number(Rational::new(1, 2).unwrap());
    assert_eq!(Expr::Pow(Box::new(p(0)), Box::new(half)).operations(), 1);
}
