//! Expressions in `x1`, `x2` and `t` for the unknown dynamics `f`, `g`, `w`.
//!
//! Parsed with `exmex`: it is maintained, MIT/Apache licensed, and compiles an expression to a
//! flat operator list that evaluates in tens of nanoseconds, which matters because RK4 evaluates
//! eight of them four times a step. (`evalexpr` is AGPL and tree-walks; `meval` is unmaintained.)
//! Only the plant evaluates these: the controller never sees them.

mod lex;

use exmex::{Express, FlatEx, FloatOpsFactory};
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// The variables an expression may name, in the order of [`Expr::eval`]'s arguments.
pub const VARIABLES: [&str; 3] = ["t", "x1", "x2"];

/// exmex with our number literals (exponents allowed, read by Rust's exact `f64::from_str`).
type Flat = FlatEx<f64, FloatOpsFactory<f64>, lex::Literal>;

/// A scalar expression of `t`, `x1`, `x2`.
#[derive(Clone, Debug)]
pub struct Expr {
    /// The text as written, or for a constant and a combination a text that parses back to
    /// the same values bit for bit.
    text: String,
    form: Form,
}

/// How an expression is held: a TOML number is kept as the very `f64` (no text round trip),
/// and a rescaled expression as its coefficients, multiplied at evaluation, so nothing is
/// re-parsed and nothing can fall back.
#[derive(Clone, Debug)]
enum Form {
    Constant(f64),
    Parsed {
        /// Boxed: exmex keeps its operator list inline (kilobytes), and serde moves values
        /// through several stack frames while parsing.
        flat: Box<Flat>,
        /// For each of exmex's (alphabetical) variables, its index in `[t, x1, x2]`.
        slots: Vec<usize>,
    },
    /// `sum c_i e_i`, evaluated left to right; never empty.
    Combination(Vec<(f64, Expr)>),
}

impl PartialEq for Expr {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Expr {
    /// Parses `text`; a malformed expression or a name other than `t`, `x1`, `x2` is an
    /// error in words, with the column inside the expression.
    pub fn parse(text: &str) -> Result<Expr, String> {
        lex::check(text).map_err(|why| format!("the expression `{text}` {why}"))?;
        let flat = Flat::parse(text).map_err(|_| {
            format!(
                "the expression `{text}` does not parse (check its operators, commas and parentheses)"
            )
        })?;
        let mut slots = Vec::new();
        for name in flat.var_names() {
            match VARIABLES.iter().position(|v| v == name) {
                Some(i) => slots.push(i),
                None => {
                    return Err(format!(
                        "the expression `{text}` names an unknown variable `{name}` (allowed: t, x1, x2)"
                    ));
                }
            }
        }
        Ok(Expr {
            text: text.to_string(),
            form: Form::Parsed {
                flat: Box::new(flat),
                slots,
            },
        })
    }

    /// A constant expression: evaluates to exactly `v`.
    pub fn constant(v: f64) -> Expr {
        Expr {
            text: format!("{v:?}"),
            form: Form::Constant(v),
        }
    }

    /// `sum c_i e_i`, exact: each term is multiplied at evaluation (an empty sum is 0).
    pub fn combination(terms: &[(f64, &Expr)]) -> Expr {
        if terms.is_empty() {
            return Expr::constant(0.0);
        }
        let text = terms
            .iter()
            .map(|(c, e)| format!("({c:?})*({})", e.text))
            .collect::<Vec<_>>()
            .join("+");
        Expr {
            text,
            form: Form::Combination(terms.iter().map(|&(c, e)| (c, e.clone())).collect()),
        }
    }

    /// `s e`, exact.
    pub fn scaled(&self, s: f64) -> Expr {
        Expr::combination(&[(s, self)])
    }

    /// The value of a constant expression (a TOML number), else `None`.
    pub fn as_constant(&self) -> Option<f64> {
        match self.form {
            Form::Constant(v) => Some(v),
            _ => None,
        }
    }

    /// The text as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Evaluates at time `t` and state `(x1, x2)`; an evaluation error gives NaN, which the
    /// plant reports as a non-finite state.
    pub fn eval(&self, t: f64, x1: f64, x2: f64) -> f64 {
        match &self.form {
            Form::Constant(v) => *v,
            Form::Parsed { flat, slots } => {
                let all = [t, x1, x2];
                let mut args = [0.0; 3];
                for (a, &s) in args.iter_mut().zip(slots) {
                    *a = all[s];
                }
                flat.eval(&args[..slots.len()]).unwrap_or(f64::NAN)
            }
            Form::Combination(terms) => {
                let mut it = terms.iter().map(|(c, e)| c * e.eval(t, x1, x2));
                let first = it.next().unwrap_or(0.0);
                it.fold(first, |acc, v| acc + v)
            }
        }
    }
}

impl Serialize for Expr {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.form {
            // A number stays a number, so a written-out world reads back the same `f64`.
            Form::Constant(v) => s.serialize_f64(v),
            _ => s.serialize_str(&self.text),
        }
    }
}

struct ExprVisitor;

impl Visitor<'_> for ExprVisitor {
    type Value = Expr;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an expression string in t, x1, x2, or a number")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Expr, E> {
        Expr::parse(v).map_err(E::custom)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Expr, E> {
        if !v.is_finite() {
            return Err(E::custom(format!("expected a finite number, found {v}")));
        }
        Ok(Expr::constant(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Expr, E> {
        crate::world::values::exact_integer(v)
            .map(Expr::constant)
            .map_err(E::custom)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Expr, E> {
        i64::try_from(v)
            .map_err(|_| {
                E::custom(format!(
                    "the integer {v} has no exact f64; write it as a float"
                ))
            })
            .and_then(|v| self.visit_i64(v))
    }
}

impl<'de> Deserialize<'de> for Expr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Expr, D::Error> {
        d.deserialize_any(ExprVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_paper_drift() {
        let e = Expr::parse("5*sin(x1*x2)").unwrap();
        assert!((e.eval(0.0, 0.3, 2.0) - 5.0 * (0.6f64).sin()).abs() < 1e-12);
        let w = Expr::parse("0.4*cos(t)").unwrap();
        assert!((w.eval(1.3, 9.0, 9.0) - 0.4 * 1.3f64.cos()).abs() < 1e-12);
        let mixed = Expr::parse("x2 - t*x1").unwrap();
        assert!((mixed.eval(2.0, 3.0, 5.0) - (5.0 - 6.0)).abs() < 1e-12);
        assert_eq!(Expr::constant(0.8).eval(0.0, 0.0, 0.0), 0.8);
    }

    #[test]
    fn rejects_unknown_names_and_garbage() {
        assert!(
            Expr::parse("x3 + 1")
                .unwrap_err()
                .contains("unknown variable `x3`")
        );
        assert!(Expr::parse("sin(x1").is_err());
    }

    /// Awkward doubles: huge, tiny, the smallest subnormal, the largest finite, 0.1 + ulp.
    fn awkward() -> Vec<f64> {
        vec![
            1e20,
            1e-5,
            5e-324,
            1.7976931348623157e308,
            f64::from_bits(0.1f64.to_bits() + 1),
            -0.0,
            -2.5e-3,
        ]
    }

    #[derive(serde::Deserialize)]
    struct One {
        e: Expr,
    }

    /// A TOML number in an expression field is that very `f64`; it once went through
    /// `format!("{v:?}")` into exmex, which read `1e20` as an error and fell back to 0.
    #[test]
    fn a_toml_number_is_that_number_bit_for_bit() {
        for v in awkward() {
            let one: One = toml::from_str(&format!("e = {v:?}")).unwrap();
            assert_eq!(one.e.eval(0.3, 1.0, 2.0).to_bits(), v.to_bits(), "{v:?}");
            // Its text parses back to the same value, and it serializes as a number.
            let back = Expr::parse(one.e.text()).unwrap();
            assert_eq!(back.eval(0.0, 0.0, 0.0).to_bits(), v.to_bits(), "{v:?}");
        }
        let one: One = toml::from_str("e = 3").unwrap();
        assert_eq!(one.e.eval(0.0, 0.0, 0.0), 3.0);
        let err = toml::from_str::<One>("e = 9007199254740993").err().unwrap();
        assert!(err.message().contains("no exact f64"), "{err}");
    }

    /// exmex's default literals have no exponent: `1e5` was `1`, the constant `e`, then `5`.
    #[test]
    fn text_takes_scientific_notation_exactly() {
        let e = Expr::parse("0.00005*1e5").unwrap();
        assert_eq!(e.eval(0.0, 0.0, 0.0), 0.00005 * 1e5);
        let e = Expr::parse("2.5E-3*x1 + 1e+20").unwrap();
        assert_eq!(e.eval(0.0, 2.0, 0.0), 2.5e-3 * 2.0 + 1e20);
        assert_eq!(Expr::parse("5e-324").unwrap().eval(0.0, 0.0, 0.0), 5e-324);
        let err = Expr::parse("0.00005*1e").unwrap_err();
        assert!(
            err.contains("column 9") && err.contains("exponent"),
            "{err}"
        );
        assert!(!err.contains("ops") && !err.contains("node"), "{err}");
    }

    /// A scaled expression multiplies at evaluation; its text once had to re-parse, and fell
    /// back to the unscaled expression when it did not (any scale printed as `1e-5`).
    #[test]
    fn scaling_and_combining_are_exact() {
        let x1 = Expr::parse("x1").unwrap();
        for s in awkward() {
            assert_eq!(
                x1.scaled(s).eval(0.0, 3.0, 0.0).to_bits(),
                (s * 3.0).to_bits()
            );
            let c = Expr::constant(1e20).scaled(s);
            assert_eq!(c.eval(0.0, 0.0, 0.0).to_bits(), (s * 1e20).to_bits());
            let sum = Expr::combination(&[(s, &x1), (0.5, &c)]);
            let want = s * 3.0 + 0.5 * (s * 1e20);
            assert_eq!(sum.eval(0.0, 3.0, 0.0).to_bits(), want.to_bits());
            // The text reads back to the same values.
            let back = Expr::parse(sum.text()).unwrap();
            assert_eq!(
                back.eval(0.0, 3.0, 0.0).to_bits(),
                want.to_bits(),
                "{}",
                sum.text()
            );
        }
    }
}
