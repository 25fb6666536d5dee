//! Floats as the trace writes them: the text of Rust's `{}` (Display), but about ten times
//! cheaper (issue #28: formatting was half of a whole run).
//!
//! Rust's Display gives the shortest digits that round-trip, never an exponent (`1e-7` is
//! `0.0000001`, `1e20` is `100000000000000000000`), `-0` for minus zero, `NaN`, `inf`, `-inf`.
//! `zmij` (already built for `serde_json`) finds the same shortest digits, closest to the value,
//! but writes them as `1.0`, `1e-7` or `1.234e33`. Here its text is read back into digits and
//! a decimal point, and laid out as Display would. The tests compare the two on millions of
//! random and edge-case values.

use std::fmt::Write as _;

/// Appends `v` exactly as `write!(out, "{v}")` would.
pub fn push_f64(out: &mut String, v: f64) {
    if !v.is_finite() {
        out.push_str(if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(v);
    if fixed(out, text, v) {
        return;
    }
    if !lay_out(out, text.as_bytes(), v) {
        // Not a form zmij is known to write: std's own text, slower but the same.
        let _ = write!(out, "{v}");
    }
}

/// The common case, written straight: zmij's fixed form `I.F` is Display's text once a
/// trailing `.0` is dropped, unless the value may be an exact tie (then `false`, nothing
/// written: [`lay_out`] decides).
fn fixed(out: &mut String, text: &str, v: f64) -> bool {
    let b = text.as_bytes();
    if b.contains(&b'e') {
        return false;
    }
    let Some(dot) = b.iter().position(|&c| c == b'.') else {
        return false;
    };
    let (int, frac) = (&b[..dot], &b[dot + 1..]);
    // The last digit's place: 10^k.
    let k = if frac == b"0" {
        int.iter().rev().take_while(|&&c| c == b'0').count() as i32
    } else {
        -(frac.len() as i32)
    };
    if may_tie(v, k) {
        return false;
    }
    out.push_str(if frac == b"0" { &text[..dot] } else { text });
    true
}

/// Whether `|v| = m 2^e` has the power of two an exact tie `(D + 1/2) 10^k` needs:
/// `e + tz(m) = k - 1` (the first check of [`lower_tie`], which is rarely passed).
fn may_tie(v: f64, k: i32) -> bool {
    let (m, e) = parts(v);
    m != 0 && e + m.trailing_zeros() as i32 == k - 1
}

/// `|v| = m 2^e` with `m` below `2^53`.
fn parts(v: f64) -> (u64, i32) {
    let bits = v.to_bits();
    let (frac, biased) = (bits & ((1 << 52) - 1), ((bits >> 52) & 0x7ff) as i32);
    if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased - 1075)
    }
}

/// Lays `text` (zmij's form: `-`? digits with at most one `.`, then `e[+-]N`?) out as Display
/// would, or returns `false` (writing nothing) for any other text.
fn lay_out(out: &mut String, text: &[u8], v: f64) -> bool {
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(i) => match exponent(&text[i + 1..]) {
            Some(e) => (&text[..i], e),
            None => return false,
        },
        None => (text, 0),
    };
    let mut digits = [0u8; 32];
    let (mut n, mut point) = (0usize, None);
    for &c in mantissa {
        match c {
            b'.' if point.is_none() => point = Some(n),
            b'0'..=b'9' if n < digits.len() => {
                digits[n] = c;
                n += 1;
            }
            _ => return false,
        }
    }
    // The value is 0.d1 d2 ... x 10^point once leading zeros are dropped.
    let mut point = point.unwrap_or(n) as i32 + exponent;
    let mut start = 0;
    while start < n && digits[start] == b'0' {
        start += 1;
        point -= 1;
    }
    while n > start && digits[n - 1] == b'0' {
        n -= 1;
    }
    if mantissa.is_empty() {
        return false;
    }
    // On an exact tie between two shortest candidates zmij keeps the even one, Display the
    // upper one (which then round-trips too, and is as short: an odd last digit).
    if n > start
        && digits[n - 1] % 2 == 0
        && lower_tie(v, &digits[start..n], point - (n - start) as i32)
    {
        digits[n - 1] += 1;
    }
    let Ok(d) = std::str::from_utf8(&digits[start..n]) else {
        return false;
    };
    if negative {
        out.push('-');
    }
    if d.is_empty() {
        out.push('0');
        return true;
    }
    let len = d.len() as i32;
    if point <= 0 {
        out.push_str("0.");
        zeros(out, -point);
        out.push_str(d);
    } else if point >= len {
        out.push_str(d);
        zeros(out, point - len);
    } else {
        let (int, frac) = d.split_at(point as usize);
        out.push_str(int);
        out.push('.');
        out.push_str(frac);
    }
    true
}

/// Whether `|v|` is exactly `(D + 1/2) 10^k`, `D` the decimal `digits` (at most 17 of them).
/// With `|v| = m 2^e` and `t = 2 D + 1` odd, that is `m 2^e = t 5^k 2^(k-1)`: the powers of two
/// and the odd parts must agree. An odd part of `m` is below `2^53`, so any product past that
/// is no tie.
fn lower_tie(v: f64, digits: &[u8], k: i32) -> bool {
    let (m, e) = parts(v);
    if m == 0 || digits.len() > 17 {
        return false;
    }
    let tz = m.trailing_zeros() as i32;
    if e + tz != k - 1 {
        return false;
    }
    let odd = u128::from(m >> tz);
    let t = digits
        .iter()
        .fold(0u128, |acc, &c| 10 * acc + u128::from(c - b'0'))
        * 2
        + 1;
    // One side times 5^|k|, stopping once past 2^58 (above both sides).
    let (mut small, large) = if k >= 0 { (t, odd) } else { (odd, t) };
    for _ in 0..k.unsigned_abs() {
        small *= 5;
        if small > 1 << 58 {
            return false;
        }
    }
    small == large
}

/// `[+-]?digits` as a small exponent.
fn exponent(text: &[u8]) -> Option<i32> {
    let (sign, digits) = match text.split_first()? {
        (b'-', rest) => (-1, rest),
        (b'+', rest) => (1, rest),
        _ => (1, text),
    };
    if digits.is_empty() || digits.len() > 4 {
        return None;
    }
    let mut e = 0i32;
    for &c in digits {
        if !c.is_ascii_digit() {
            return None;
        }
        e = 10 * e + i32::from(c - b'0');
    }
    Some(sign * e)
}

fn zeros(out: &mut String, n: i32) {
    for _ in 0..n {
        out.push('0');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn display(v: f64) -> String {
        format!("{v}")
    }

    fn ours(v: f64) -> String {
        let mut s = String::new();
        push_f64(&mut s, v);
        s
    }

    /// A deterministic generator (splitmix64): the same cases every run, no seed file.
    struct Mix(u64);
    impl Mix {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
    }

    fn check(v: f64) {
        assert_eq!(ours(v), display(v), "bits {:#018x}", v.to_bits());
    }

    /// The named edge cases, and every power of ten and power of two with both neighbours.
    #[test]
    fn edge_cases_match_display() {
        let named = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.2 + 0.1,
            1e-7,
            1e-5,
            1e15,
            1e16,
            1e17,
            1e21,
            123456789012345680.0,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            5e-324,
            9007199254740993.0,
            4.35,
            0.3,
            2.0f64.powi(-1074),
            // Exact ties between two shortest candidates (zmij alone would write ...312, ...599.2).
            2.0f64.powi(-25),
            f64::from_bits(0x431d_a77f_f695_4edd), // 2086735591068599.25
        ];
        for v in named {
            check(v);
        }
        for e in -324..=308 {
            let p: f64 = format!("1e{e}").parse().expect("a power of ten parses");
            for v in [p, p.next_up(), p.next_down(), -p, 3.0 * p, 7.0 * p] {
                check(v);
            }
        }
        for e in -1074..=1023 {
            let p = 2.0f64.powi(e);
            for v in [p, p.next_up(), p.next_down(), -p] {
                check(v);
            }
        }
        for i in -100_000i64..=100_000 {
            check(i as f64);
            check(i as f64 / 1000.0);
        }
    }

    fn random(count: u64, seed: u64) {
        let mut rng = Mix(seed);
        for k in 0..count {
            let bits = rng.next();
            // Every bit pattern (all exponents, subnormals, NaNs), and values of a trace's scale.
            check(f64::from_bits(bits));
            let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
            check((unit - 0.5) * 10f64.powi((k % 13) as i32 - 6));
            check(f64::from_bits(bits & 0x800f_ffff_ffff_ffff)); // subnormal
        }
    }

    /// A million and a half random values: uniform bit patterns, trace-scale values, subnormals.
    #[test]
    fn random_values_match_display() {
        random(500_000, 28);
    }

    /// Three hundred million more (`cargo test --release --lib decimal -- --ignored`: 3.5 min of
    /// CPU, 8 min on the shared machine).
    #[test]
    #[ignore]
    fn many_random_values_match_display() {
        random(100_000_000, 0x28_28);
    }

    /// Text that is not zmij's form is refused (nothing written), not misread.
    #[test]
    fn foreign_text_is_refused() {
        for bad in [
            "", "e5", "-", "1e", "1e+", "1..0", "1x", "1e99999", "--1", "1.5e-x",
        ] {
            let mut s = String::new();
            assert!(
                !lay_out(&mut s, bad.as_bytes(), 1.0),
                "{bad} was accepted as {s}"
            );
            assert!(s.is_empty(), "{bad} wrote {s}");
        }
        let mut s = String::new();
        assert!(lay_out(&mut s, b"-1.25e-3", -1.25e-3));
        assert_eq!(s, "-0.00125");
    }
}
