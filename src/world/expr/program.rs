//! An expression compiled to a postfix program and evaluated on a small stack, both in time
//! linear in its length (issue #25).
//!
//! exmex, used before, evaluates its flat operator list with a bit set of consumed operands
//! whose look-back scans every consumed word (quadratic in a long sum: a 20,000-term field
//! kept `vcz check` busy past 60 s), and folds constants with `Vec::remove` (quadratic in a
//! long sum of numbers). Here the tokens [`super::lex`] has checked are ordered by the
//! shunting-yard rule with explicit stacks (no recursion, so no nesting depth overflows), and
//! the program's stack depth is known before the first evaluation.
//!
//! Precedence, tightest first: `^` (right to left), a sign (`-x1^2` is `-(x1^2)`), `*` and `/`,
//! `+` and `-` (each left to right). A function takes its argument in parentheses; `atan2`,
//! `min` and `max` take two, separated by a comma.

use super::lex::Tok;

/// A one-argument function.
type Unary = fn(f64) -> f64;
/// A two-argument function.
type Binary = fn(f64, f64) -> f64;

/// One instruction of the program.
#[derive(Clone, Copy)]
enum Op {
    Num(f64),
    /// `t`, `x1`, `x2`: an index into the arguments.
    Var(usize),
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Unary(Unary),
    Binary(Binary),
}

/// What waits on the operator stack.
#[derive(Clone, Copy)]
enum Pending {
    /// A binary operator or a sign, with its precedence.
    Op(Op, u8),
    /// `(`: a group, or a call of a function taking `arity` arguments, with the commas seen.
    Open {
        call: Option<(Op, usize)>,
        commas: usize,
        col: usize,
    },
}

/// The program; its text lives in [`super::Expr`].
#[derive(Clone)]
pub struct Program {
    ops: Vec<Op>,
    depth: usize,
}

impl std::fmt::Debug for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Program({} ops, depth {})", self.ops.len(), self.depth)
    }
}

/// Precedence of a binary operator and whether it groups to the right.
fn binary(c: char) -> (Op, u8, bool) {
    match c {
        '^' => (Op::Pow, 4, true),
        '*' => (Op::Mul, 2, false),
        '/' => (Op::Div, 2, false),
        '-' => (Op::Sub, 1, false),
        _ => (Op::Add, 1, false),
    }
}

/// A sign binds below `^` and above `*`.
const SIGN: u8 = 3;

fn constant(name: &str) -> Option<f64> {
    use std::f64::consts::{E, PI, TAU};
    match name {
        "PI" | "π" => Some(PI),
        "E" | "e" => Some(E),
        "TAU" | "τ" => Some(TAU),
        _ => None,
    }
}

/// The function named `name` and its number of arguments.
fn function(name: &str) -> Option<(Op, usize)> {
    let u = |f: Unary| Some((Op::Unary(f), 1));
    let b = |f: Binary| Some((Op::Binary(f), 2));
    match name {
        "abs" => u(f64::abs),
        "signum" => u(f64::signum),
        "sin" => u(f64::sin),
        "cos" => u(f64::cos),
        "tan" => u(f64::tan),
        "asin" => u(f64::asin),
        "acos" => u(f64::acos),
        "atan" => u(f64::atan),
        "sinh" => u(f64::sinh),
        "cosh" => u(f64::cosh),
        "tanh" => u(f64::tanh),
        "asinh" => u(f64::asinh),
        "acosh" => u(f64::acosh),
        "atanh" => u(f64::atanh),
        "floor" => u(f64::floor),
        "round" => u(f64::round),
        "ceil" => u(f64::ceil),
        "trunc" => u(f64::trunc),
        "fract" => u(f64::fract),
        "exp" => u(f64::exp),
        "sqrt" => u(f64::sqrt),
        "cbrt" => u(f64::cbrt),
        "ln" | "log" => u(f64::ln),
        "log2" => u(f64::log2),
        "log10" => u(f64::log10),
        "atan2" => b(f64::atan2),
        "min" => b(f64::min),
        "max" => b(f64::max),
        _ => None,
    }
}

/// An operand: a number, a variable or a constant.
fn operand(text: &str) -> Result<Op, String> {
    if let Some(i) = super::VARIABLES.iter().position(|v| *v == text) {
        return Ok(Op::Var(i));
    }
    if let Some(v) = constant(text) {
        return Ok(Op::Num(v));
    }
    text.parse::<f64>()
        .map(Op::Num)
        .map_err(|_| format!("has a number `{text}` that does not read"))
}

impl Program {
    /// Orders `tokens` (already checked by [`super::lex::check`]) into a postfix program.
    pub fn compile(tokens: &[(Tok<'_>, usize)]) -> Result<Program, String> {
        let mut ops = Vec::with_capacity(tokens.len());
        let mut stack: Vec<Pending> = Vec::new();
        let mut after_operand = false;
        let mut k = 0;
        while k < tokens.len() {
            let (tok, col) = tokens[k];
            k += 1;
            match tok {
                Tok::Operand(text) => ops.push(operand(text)?),
                Tok::Op(c) if !after_operand => {
                    if c == '-' {
                        stack.push(Pending::Op(Op::Neg, SIGN));
                    }
                }
                Tok::Op(c) => {
                    let (op, prec, right) = binary(c);
                    while let Some(&Pending::Op(top, p)) = stack.last() {
                        if p > prec || (p == prec && !right) {
                            ops.push(top);
                            stack.pop();
                        } else {
                            break;
                        }
                    }
                    stack.push(Pending::Op(op, prec));
                }
                Tok::Function(name) => {
                    let call = function(name)
                        .ok_or_else(|| format!("names an unknown function `{name}`"))?;
                    if !matches!(tokens.get(k), Some((Tok::Open, _))) {
                        return Err(format!(
                            "does not parse: the function `{name}` at column {col} takes its \
                             argument in parentheses"
                        ));
                    }
                    k += 1;
                    stack.push(Pending::Open {
                        call: Some(call),
                        commas: 0,
                        col,
                    });
                }
                Tok::Open => stack.push(Pending::Open {
                    call: None,
                    commas: 0,
                    col,
                }),
                Tok::Comma | Tok::Close => close(tok, col, &mut stack, &mut ops)?,
            }
            after_operand = matches!(tok, Tok::Operand(_) | Tok::Close);
        }
        while let Some(p) = stack.pop() {
            match p {
                Pending::Op(op, _) => ops.push(op),
                Pending::Open { col, .. } => {
                    return Err(format!(
                        "does not parse: the `(` at column {col} is never closed"
                    ));
                }
            }
        }
        let depth = depth(&ops).ok_or("does not parse (an operand is missing)")?;
        Ok(Program { ops, depth })
    }

    /// Instructions in the program: what one evaluation costs.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// The value at `args = [t, x1, x2]`.
    pub fn eval(&self, args: [f64; 3]) -> f64 {
        const SMALL: usize = 32;
        if self.depth <= SMALL {
            run(&self.ops, args, &mut [0.0; SMALL])
        } else {
            run(&self.ops, args, &mut vec![0.0; self.depth])
        }
    }
}

/// A `,` or `)`: emits the operators back to the innermost `(`, and at `)` the call.
fn close(
    tok: Tok<'_>,
    col: usize,
    stack: &mut Vec<Pending>,
    ops: &mut Vec<Op>,
) -> Result<(), String> {
    loop {
        match stack.pop() {
            Some(Pending::Op(op, _)) => ops.push(op),
            Some(Pending::Open {
                call,
                commas,
                col: open,
            }) => {
                let arity = call.map_or(1, |c| c.1);
                if tok == Tok::Comma {
                    if commas + 1 >= arity {
                        return Err(format!(
                            "does not parse: the comma at column {col} has no place (only \
                             atan2, min and max take two arguments)"
                        ));
                    }
                    stack.push(Pending::Open {
                        call,
                        commas: commas + 1,
                        col: open,
                    });
                    return Ok(());
                }
                if commas + 1 != arity {
                    return Err(format!(
                        "does not parse: the call at column {open} takes {arity} arguments"
                    ));
                }
                if let Some((f, _)) = call {
                    ops.push(f);
                }
                return Ok(());
            }
            None => {
                return Err(format!(
                    "does not parse: the `)` at column {col} has no matching `(`"
                ));
            }
        }
    }
}

/// The deepest stack `ops` needs, or `None` when an operator lacks an operand or more than
/// one value is left.
fn depth(ops: &[Op]) -> Option<usize> {
    let (mut now, mut most) = (0usize, 0usize);
    for op in ops {
        match op {
            Op::Num(_) | Op::Var(_) => now += 1,
            Op::Neg | Op::Unary(_) if now >= 1 => {}
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Binary(_) if now >= 2 => {
                now -= 1;
            }
            _ => return None,
        }
        most = most.max(now);
    }
    (now == 1).then_some(most)
}

/// Runs the program on `stack` (at least its depth long).
fn run(ops: &[Op], args: [f64; 3], stack: &mut [f64]) -> f64 {
    let mut n = 0;
    // Pops the right operand into `b` and applies `f` to the new top and `b`.
    macro_rules! bin {
        (|$a:ident, $b:ident| $e:expr) => {{
            n -= 1;
            let ($a, $b) = (stack[n - 1], stack[n]);
            stack[n - 1] = $e;
        }};
    }
    for op in ops {
        match *op {
            Op::Num(v) => {
                stack[n] = v;
                n += 1;
            }
            Op::Var(i) => {
                stack[n] = args[i];
                n += 1;
            }
            Op::Neg => stack[n - 1] = -stack[n - 1],
            Op::Unary(f) => stack[n - 1] = f(stack[n - 1]),
            Op::Add => bin!(|a, b| a + b),
            Op::Sub => bin!(|a, b| a - b),
            Op::Mul => bin!(|a, b| a * b),
            Op::Div => bin!(|a, b| a / b),
            Op::Pow => bin!(|a, b| a.powf(b)),
            Op::Binary(f) => bin!(|a, b| f(a, b)),
        }
    }
    stack[0]
}

#[cfg(test)]
mod tests {
    use super::super::lex;
    use super::*;

    fn at(text: &str, t: f64, x1: f64, x2: f64) -> f64 {
        let toks = lex::check(text).unwrap();
        Program::compile(&toks).unwrap().eval([t, x1, x2])
    }

    #[test]
    fn precedence_is_the_usual_one() {
        assert_eq!(at("-x1^2", 0.0, 3.0, 0.0), -9.0);
        assert_eq!(at("2^3^2", 0.0, 0.0, 0.0), 512.0);
        assert_eq!(at("8/4/2", 0.0, 0.0, 0.0), 1.0);
        assert_eq!(at("1-2-3", 0.0, 0.0, 0.0), -4.0);
        assert_eq!(at("2*-t", 5.0, 0.0, 0.0), -10.0);
        assert_eq!(at("2^-1", 0.0, 0.0, 0.0), 0.5);
        assert_eq!(at("-(1+2)*3", 0.0, 0.0, 0.0), -9.0);
        assert_eq!(at("atan2(x1, x2)", 0.0, 1.0, 2.0), 1f64.atan2(2.0));
        assert_eq!(at("max(min(x1, 2), -x2)", 0.0, 3.0, 1.0), 2.0);
        assert_eq!(at("sin(x1)^2 + cos(x1)^2", 0.0, 0.3, 0.0).round(), 1.0);
        assert_eq!(at("+PI - π", 0.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn calls_take_their_arguments_in_parentheses() {
        let err = |text: &str| {
            let toks = lex::check(text).unwrap();
            Program::compile(&toks).unwrap_err()
        };
        assert!(
            err("sin x1").contains("in parentheses"),
            "{}",
            err("sin x1")
        );
        assert!(err("atan2(x1)").contains("takes 2 arguments"));
        assert!(err("sin(x1, x2)").contains("comma at column 7"));
        assert!(err("(x1, x2)").contains("comma"));
    }

    #[test]
    fn deep_nesting_and_long_sums_need_no_recursion() {
        let n = 200_000;
        let nested = format!("{}x1{}", "(".repeat(n), ")".repeat(n));
        assert_eq!(at(&nested, 0.0, 2.5, 0.0), 2.5);
        let sum = vec!["x1"; n].join("+");
        assert_eq!(at(&sum, 0.0, 1.0, 0.0), n as f64);
        let power = vec!["1"; n].join("^");
        assert_eq!(at(&power, 0.0, 0.0, 0.0), 1.0);
    }
}
