//! The CSV files: interaction sequences and transition counts (docs/interfaces.md).

use super::error::LoadError;
use foresight_core::model::TransitionCounts;
use std::collections::BTreeMap;
use std::path::Path;

fn reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes())
}

fn check_header(path: &Path, rdr: &mut csv::Reader<&[u8]>, want: &[&str]) -> Result<(), LoadError> {
    let h = rdr.headers().map_err(|e| LoadError::line(path, 1, e.to_string()))?;
    let got: Vec<&str> = h.iter().collect();
    if got != want {
        return Err(LoadError::line(path, 1, format!("header must be `{}`, got `{}`", want.join(","), got.join(","))));
    }
    Ok(())
}

fn records<'a>(
    path: &'a Path,
    rdr: &'a mut csv::Reader<&'a [u8]>,
) -> impl Iterator<Item = Result<(u64, csv::StringRecord), LoadError>> + 'a {
    rdr.records().map(move |r| {
        let r = r.map_err(|e| LoadError::line(path, e.position().map_or(0, |p| p.line()), e.to_string()))?;
        let line = r.position().map_or(0, |p| p.line());
        Ok((line, r))
    })
}

/// `interaction_model.csv`: `from,to,count`.
pub fn parse_counts(path: &Path, text: &str) -> Result<TransitionCounts, LoadError> {
    let mut rdr = reader(text);
    check_header(path, &mut rdr, &["from", "to", "count"])?;
    let mut counts = TransitionCounts::new();
    let mut total = 0u64;
    for rec in records(path, &mut rdr) {
        let (line, r) = rec?;
        let (from, to) = (&r[0], &r[1]);
        if from.is_empty() || to.is_empty() {
            return Err(LoadError::line(path, line, "empty class"));
        }
        let n: u64 = r[2]
            .parse()
            .map_err(|_| LoadError::line(path, line, format!("count `{}` is not a non-negative integer", &r[2])))?;
        total = total
            .checked_add(n)
            .ok_or_else(|| LoadError::line(path, line, format!("count {n} makes the total overflow 64 bits")))?;
        counts.add(from, to, n);
    }
    Ok(counts)
}

/// Writes counts back in the same format, sorted.
pub fn format_counts(counts: &TransitionCounts) -> String {
    let mut out = String::from("from,to,count\n");
    for (f, t, n) in counts.iter() {
        out.push_str(&format!("{f},{t},{n}\n"));
    }
    out
}

/// `interactions.csv`: `sequence_id,step,object_class`; returns the class sequences in
/// order of sequence id, each sorted by step. Repeated steps are an error.
pub fn parse_sequences(path: &Path, text: &str) -> Result<Vec<Vec<String>>, LoadError> {
    let mut rdr = reader(text);
    check_header(path, &mut rdr, &["sequence_id", "step", "object_class"])?;
    let mut seqs: BTreeMap<String, BTreeMap<i64, String>> = BTreeMap::new();
    for rec in records(path, &mut rdr) {
        let (line, r) = rec?;
        let step: i64 =
            r[1].parse().map_err(|_| LoadError::line(path, line, format!("step `{}` is not an integer", &r[1])))?;
        if r[2].is_empty() {
            return Err(LoadError::line(path, line, "empty object_class"));
        }
        if seqs.entry(r[0].to_string()).or_default().insert(step, r[2].to_string()).is_some() {
            return Err(LoadError::line(path, line, format!("sequence `{}` repeats step {step}", &r[0])));
        }
    }
    Ok(seqs.into_values().map(|s| s.into_values().collect()).collect())
}

#[cfg(test)]
mod tests {
    #[test]
    fn counts_that_overflow_are_an_error_naming_the_line() {
        let text = format!("from,to,count\na,b,{}\nb,a,1\n", u64::MAX);
        let e = parse_counts(Path::new("m.csv"), &text).unwrap_err().to_string();
        assert!(e.contains("m.csv: line 3") && e.contains("overflow"), "{e}");
        let ok = format!("from,to,count\na,b,{}\n", u64::MAX);
        assert_eq!(parse_counts(Path::new("m.csv"), &ok).unwrap().total(), u64::MAX);
    }

    use super::*;

    #[test]
    fn counts_round_trip() {
        let c = parse_counts(Path::new("m.csv"), "from,to,count\ncup,table,3\nbed, wardrobe ,2\n").unwrap();
        assert_eq!(c.get("cup", "table"), 3);
        assert_eq!(c.get("bed", "wardrobe"), 2);
        assert_eq!(parse_counts(Path::new("m.csv"), &format_counts(&c)).unwrap(), c);
    }

    #[test]
    fn bad_rows_name_the_line() {
        let e = parse_counts(Path::new("m.csv"), "from,to,count\ncup,table,3\ncup,bed,-1\n").unwrap_err().to_string();
        assert!(e.contains("m.csv: line 3") && e.contains("-1"), "{e}");
        let e = parse_counts(Path::new("m.csv"), "a,b\n").unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("header"), "{e}");
        let e = parse_counts(Path::new("m.csv"), "from,to,count\ncup,table\n").unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
    }

    #[test]
    fn sequences_are_ordered_by_step() {
        let s = parse_sequences(Path::new("i.csv"), "sequence_id,step,object_class\na,2,table\na,1,cup\nb,0,bed\n")
            .unwrap();
        assert_eq!(s, vec![vec!["cup".to_string(), "table".into()], vec!["bed".into()]]);
        let e = parse_sequences(Path::new("i.csv"), "sequence_id,step,object_class\na,1,cup\na,1,bed\n").unwrap_err();
        assert!(e.to_string().contains("line 3"));
    }
}
