//! Expressions in `x1`, `x2` and `t` for the unknown dynamics `f`, `g`, `w`.
//!
//! Parsed with `exmex`: it is maintained, MIT/Apache licensed, and compiles an expression to a
//! flat operator list that evaluates in tens of nanoseconds, which matters because RK4 evaluates
//! eight of them four times a step. (`evalexpr` is AGPL and tree-walks; `meval` is unmaintained.)
//! Only the plant evaluates these: the controller never sees them.

use exmex::prelude::*;
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// The variables an expression may name, in the order of [`Expr::eval`]'s arguments.
pub const VARIABLES: [&str; 3] = ["t", "x1", "x2"];

/// A parsed scalar expression of `t`, `x1`, `x2`.
#[derive(Clone, Debug)]
pub struct Expr {
    text: String,
    /// Boxed: exmex keeps its operator list inline (kilobytes), and serde moves values
    /// through several stack frames while parsing.
    flat: Box<FlatEx<f64>>,
    /// For each of exmex's (alphabetical) variables, its index in `[t, x1, x2]`.
    slots: Vec<usize>,
}

impl PartialEq for Expr {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Expr {
    /// Parses `text`; names other than `t`, `x1`, `x2` are an error that says which.
    pub fn parse(text: &str) -> Result<Expr, String> {
        let flat = exmex::parse::<f64>(text)
            .map_err(|e| format!("the expression `{text}` does not parse: {}", e.msg()))?;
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
            flat: Box::new(flat),
            slots,
        })
    }

    /// A constant expression.
    pub fn constant(v: f64) -> Expr {
        Expr::parse(&format!("{v:?}")).unwrap_or_else(|_| Expr {
            text: "0".into(),
            flat: Box::new(exmex::parse::<f64>("0").expect("literal 0 parses")),
            slots: vec![],
        })
    }

    /// The text as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Evaluates at time `t` and state `(x1, x2)`; an evaluation error gives NaN, which the
    /// plant reports as a non-finite state.
    pub fn eval(&self, t: f64, x1: f64, x2: f64) -> f64 {
        let all = [t, x1, x2];
        let mut args = [0.0; 3];
        for (a, &s) in args.iter_mut().zip(&self.slots) {
            *a = all[s];
        }
        self.flat
            .eval(&args[..self.slots.len()])
            .unwrap_or(f64::NAN)
    }
}

impl Serialize for Expr {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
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
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Expr, E> {
        self.visit_f64(v as f64)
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
}
