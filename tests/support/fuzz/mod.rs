//! Text mutators for the world fuzz harness: numbers to extremes, deleted lines, duplicated
//! tables, swapped types. Every mutant is a function of (seed, corpus), nothing else.

pub mod alloc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Numbers at the edges: zeros, subnormals, the largest floats, integers past every width,
/// and strings a careless user might mean as numbers.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "-0.0",
    "1e-320",
    "5e-324",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e16",
    "1e-9",
    "-1",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "nan",
    "inf",
    "-inf",
    "\"NaN\"",
    "\"1e308\"",
    "1e6",
    "4294967296",
];

/// Values of other types: a string, an array, a table, a boolean, an empty array.
const SWAPS: &[&str] = &[
    "\"x\"",
    "[1.0, 2.0]",
    "[]",
    "{ a = 1 }",
    "{}",
    "true",
    "[[1, 2], [3]]",
    "[\"a\", 1]",
    "1",
];

/// One mutation of `text`, chosen by `rng`; `None` when the text has nothing to mutate.
fn mutate_once(text: &str, rng: &mut ChaCha8Rng) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return None;
    }
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    if rng.random_bool(0.01) {
        return long_expression(text, rng);
    }
    match rng.random_range(0..10) {
        0..=4 => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return None;
            }
            let (a, b) = spans[rng.random_range(0..spans.len())];
            let x = EXTREMES[rng.random_range(0..EXTREMES.len())];
            return Some(format!("{}{x}{}", &text[..a], &text[b..]));
        }
        5 => {
            out.remove(rng.random_range(0..out.len()));
        }
        6 => {
            let heads: Vec<usize> = (0..out.len())
                .filter(|&i| out[i].starts_with('['))
                .collect();
            if heads.is_empty() {
                return None;
            }
            let h = heads[rng.random_range(0..heads.len())];
            let end = (h + 1..out.len())
                .find(|&i| out[i].starts_with('['))
                .unwrap_or(out.len());
            let table: Vec<String> = out[h..end].to_vec();
            let at = if rng.random_bool(0.5) { end } else { out.len() };
            out.splice(at..at, table);
        }
        _ => {
            let assigns: Vec<usize> = (0..out.len())
                .filter(|&i| !out[i].starts_with('[') && out[i].contains(" = "))
                .collect();
            if assigns.is_empty() {
                return None;
            }
            let i = assigns[rng.random_range(0..assigns.len())];
            let key = out[i].split(" = ").next().unwrap_or("").to_string();
            let v = SWAPS[rng.random_range(0..SWAPS.len())];
            out[i] = format!("{key} = {v}");
        }
    }
    Some(out.join("\n") + "\n")
}

/// The longest expression text a world may hold (`vcz::world::expr::MAX_LENGTH`).
const LIMIT: usize = vcz::world::expr::MAX_LENGTH;

/// An expression string (`"...x1..."`) grown to a sum of copies of itself: a length drawn up
/// to the limit (log-uniformly), at the limit, or just past it.
fn long_expression(text: &str, rng: &mut ChaCha8Rng) -> Option<String> {
    let quoted: Vec<(usize, usize)> = text
        .match_indices('"')
        .map(|(i, _)| i)
        .collect::<Vec<_>>()
        .chunks_exact(2)
        .map(|p| (p[0] + 1, p[1]))
        .filter(|&(a, b)| {
            let e = &text[a..b];
            ["x1", "x2", "t"].iter().any(|v| e.contains(v)) && !e.contains(' ')
        })
        .collect();
    if quoted.is_empty() {
        return None;
    }
    let (a, b) = quoted[rng.random_range(0..quoted.len())];
    let term = format!("({})", &text[a..b]);
    let target = match rng.random_range(0..4) {
        0 => LIMIT,
        1 => LIMIT + 1,
        _ => 10f64.powf(rng.random_range(2.0..LIMIT.ilog10() as f64)) as usize,
    };
    // `n` terms joined by `+` fit in `target`; `+0`s and a space make it exactly that long.
    let n = 1.max((target + 1) / (term.len() + 1));
    let mut grown = vec![term.as_str(); n].join("+");
    while grown.len() + 2 <= target {
        grown.push_str("+0");
    }
    if grown.len() < target {
        grown.push(' ');
    }
    Some(format!("{}{grown}{}", &text[..a], &text[b..]))
}

/// Byte spans of the number literals in `text` (digits with sign, point and exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let a = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len()
            && (b[j].is_ascii_digit()
                || b[j] == b'.'
                || b[j] == b'e'
                || b[j] == b'E'
                || ((b[j] == b'-' || b[j] == b'+') && matches!(b[j - 1], b'e' | b'E')))
        {
            j += 1;
        }
        spans.push((a, j));
        i = j;
    }
    spans
}

/// One mutant: its name (base file, seed, index) and text.
pub struct Mutant {
    pub name: String,
    pub text: String,
}

/// `count` mutants of the `corpus` files, round robin, each one mutation, or 2 to 3 stacked (three in ten),
/// all drawn from one ChaCha stream seeded with `seed`.
pub fn mutants(corpus: &[(String, String)], seed: u64, count: usize) -> Vec<Mutant> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    let mut k = 0usize;
    while out.len() < count && k < count * 4 {
        let (name, base) = &corpus[k % corpus.len()];
        k += 1;
        let mut text = base.clone();
        let n = if rng.random_bool(0.7) {
            1
        } else {
            rng.random_range(2..=3)
        };
        for _ in 0..n {
            if let Some(t) = mutate_once(&text, &mut rng) {
                text = t;
            }
        }
        out.push(Mutant {
            name: format!("{name} (seed {seed}, mutant {})", out.len()),
            text,
        });
    }
    out
}

#[test]
fn number_spans_find_signed_floats_and_skip_names() {
    let t = "x1 = -2.5e-3\nv = [0.4, -0.4]\nf = \"5*sin(x1)\"";
    let got: Vec<&str> = number_spans(t).iter().map(|&(a, b)| &t[a..b]).collect();
    assert_eq!(got, ["-2.5e-3", "0.4", "-0.4", "5"]);
}
