//! Splitting Fortran-style numeric text into numbers, including fields that touch.

/// Split `line` into numbers: whitespace separates, and inside a chunk a new number
/// starts wherever the previous one is complete, so `1.23E+00-4.56E-01` gives two
/// values. Exponent markers `E`, `e`, `D`, `d` are accepted, and so is Fortran's form
/// without a marker (`1.00000-300` is 1e-300, `1.0+005` is 1e5, `-2.5-12` is -2.5e-12),
/// see [`number_prefix`]. Returns the parsed values with their text, or the offending
/// chunk.
pub(crate) fn scan_numbers(line: &str) -> Result<Vec<(f64, &str)>, String> {
    let mut out = Vec::new();
    for chunk in line.split_whitespace() {
        let mut rest = chunk;
        while !rest.is_empty() {
            let (len, bare_exp) = number_prefix(rest.as_bytes());
            if len == 0 {
                return Err(format!("`{chunk}` is not a number"));
            }
            let text = &rest[..len];
            let v = to_f64(text, bare_exp).ok_or_else(|| format!("`{chunk}` is not a number"))?;
            out.push((v, text));
            rest = &rest[len..];
        }
    }
    Ok(out)
}

/// `s` (surrounding whitespace ignored) as one number in any form [`scan_numbers`]
/// reads, or `None` when it is not exactly one number.
pub(crate) fn parse_number(s: &str) -> Option<f64> {
    let t = s.trim();
    let (len, bare_exp) = number_prefix(t.as_bytes());
    if len == 0 || len != t.len() {
        return None;
    }
    to_f64(t, bare_exp)
}

fn to_f64(text: &str, bare_exp: Option<usize>) -> Option<f64> {
    let mut t = text.replace(['D', 'd'], "E");
    if let Some(at) = bare_exp {
        t.insert(at, 'E');
    }
    t.parse().ok()
}

/// Length of the longest prefix of `b` of the form
/// `[+-]?digits[.digits]([EeDd][+-]?digits)?`, or `[+-]?digits.digits[+-]digits` (an
/// exponent without a marker, as Fortran prints three-digit exponents), with the offset
/// of that bare exponent's sign. A bare exponent needs a decimal point in the mantissa
/// and must not be followed by `.` or an exponent marker: `1.0-2.0` stays two numbers
/// (1.0 and -2.0), and integers that touch (`10-5`) are not read as exponents.
pub(crate) fn number_prefix(b: &[u8]) -> (usize, Option<usize>) {
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let d0 = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut nd = i - d0;
    let mut point = false;
    if i < b.len() && b[i] == b'.' {
        point = true;
        i += 1;
        let f0 = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        nd += i - f0;
    }
    if nd == 0 {
        return (0, None);
    }
    if i < b.len() && matches!(b[i], b'E' | b'e' | b'D' | b'd') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let e0 = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > e0 {
            i = j;
        }
    } else if point && i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        let e0 = i + 1;
        let mut j = e0;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        let ends = j == b.len() || !matches!(b[j], b'.' | b'E' | b'e' | b'D' | b'd');
        if j > e0 && ends {
            return (j, Some(i));
        }
    }
    (i, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_fields() {
        let v: Vec<f64> = scan_numbers(" 1.23E+00-4.56E-01  7.0e-3 2 -1.5D+02")
            .unwrap()
            .into_iter()
            .map(|x| x.0)
            .collect();
        assert_eq!(v, vec![1.23, -0.456, 0.007, 2.0, -150.0]);
        assert!(scan_numbers("1.0 abc").is_err());
        assert_eq!(scan_numbers("0.00000E+000").unwrap().len(), 1);
    }

    #[test]
    fn fortran_exponents_without_a_marker() {
        let v =
            |s: &str| -> Vec<f64> { scan_numbers(s).unwrap().into_iter().map(|x| x.0).collect() };
        assert_eq!(v("1.00000-300"), vec![1.0e-300]);
        assert_eq!(v("1.0+005"), vec![1.0e5]);
        assert_eq!(v("-2.5-12"), vec![-2.5e-12]);
        assert_eq!(
            v("1.00000-300-2.5-12 3.0+2"),
            vec![1.0e-300, -2.5e-12, 300.0]
        );
        // ordinary numbers and touching fields unchanged
        assert_eq!(v("1.0-2.0"), vec![1.0, -2.0]);
        assert_eq!(v("1.0-2.0E+01"), vec![1.0, -20.0]);
        assert_eq!(v("10-5 -3 +4 2.5"), vec![10.0, -5.0, -3.0, 4.0, 2.5]);
        assert_eq!(v("1.23E+00-4.56E-01"), vec![1.23, -0.456]);
        assert_eq!(parse_number(" 1.00000-300 "), Some(1.0e-300));
        assert_eq!(parse_number("-2.5e3"), Some(-2500.0));
        assert_eq!(parse_number("1.0 2.0"), None);
        assert_eq!(parse_number("abc"), None);
    }
}
