//! `--config FILE.toml`: options from a file, one table per subcommand (`[describe]`,
//! `[match]`, `["viz distance"]`, …). They are inserted as flags right after the subcommand, so
//! flags on the command line, which come later, win.

use std::ffi::OsString;

/// The argument list with `--config FILE` removed and the file's options inserted.
pub fn expand(args: Vec<OsString>) -> Result<Vec<OsString>, String> {
    let mut out = Vec::with_capacity(args.len());
    let mut path = None;
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        let s = a.to_string_lossy().to_string();
        if s == "--config" {
            path = Some(it.next().ok_or("--config needs a file")?);
        } else if let Some(p) = s.strip_prefix("--config=") {
            path = Some(OsString::from(p));
        } else {
            out.push(a);
        }
    }
    let Some(path) = path else { return Ok(out) };
    let shown = std::path::Path::new(&path).display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{shown}: {e}"))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("{shown}: {}", e.message()))?;
    // The subcommand path: the leading words that are not flags (after the program name).
    let words: Vec<String> = out
        .iter()
        .skip(1)
        .map(|a| a.to_string_lossy().to_string())
        .take_while(|a| !a.starts_with('-'))
        .collect();
    for depth in (1..=words.len().min(2)).rev() {
        let key = words[..depth].join(" ");
        let Some(section) = table.get(&key) else {
            continue;
        };
        let section = section
            .as_table()
            .ok_or_else(|| format!("{shown}: [{key}] must be a table"))?;
        let mut flags = Vec::new();
        for (k, v) in section {
            let flag = format!("--{}", k.replace('_', "-"));
            match v {
                toml::Value::Boolean(true) => flags.push(OsString::from(flag)),
                toml::Value::Boolean(false) => {}
                toml::Value::String(s) => flags.extend([OsString::from(flag), OsString::from(s)]),
                toml::Value::Integer(i) => {
                    flags.extend([OsString::from(flag), OsString::from(i.to_string())])
                }
                toml::Value::Float(x) => {
                    flags.extend([OsString::from(flag), OsString::from(x.to_string())])
                }
                toml::Value::Array(xs) => {
                    let parts: Vec<String> = xs
                        .iter()
                        .map(|x| match x {
                            toml::Value::String(s) => s.clone(),
                            toml::Value::Integer(i) => i.to_string(),
                            toml::Value::Float(x) => x.to_string(),
                            toml::Value::Boolean(b) => b.to_string(),
                            _ => String::new(),
                        })
                        .collect();
                    flags.extend([OsString::from(flag), OsString::from(parts.join(","))]);
                }
                _ => return Err(format!("{shown}: [{key}] {k}: unsupported value")),
            }
        }
        let at = 1 + depth;
        out.splice(at..at, flags);
        return Ok(out);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &[&str]) -> Vec<OsString> {
        s.iter().map(OsString::from).collect()
    }

    #[test]
    fn options_go_after_the_subcommand_and_before_the_users_flags() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "[describe]\nk = 150\nalpha = [3, 10]\narea_weighted_delta = true\n\n[\"viz distance\"]\nwidth = 1600\n").unwrap();
        let fs = f.to_str().unwrap();
        let got = expand(args(&[
            "asmw", "--config", fs, "describe", "a.off", "--k", "99",
        ]))
        .unwrap();
        assert_eq!(
            got,
            args(&[
                "asmw",
                "describe",
                "--alpha",
                "3,10",
                "--area-weighted-delta",
                "--k",
                "150",
                "a.off",
                "--k",
                "99"
            ])
        );
        let got = expand(args(&[
            "asmw",
            "viz",
            "distance",
            "a.off",
            &format!("--config={fs}"),
        ]))
        .unwrap();
        assert_eq!(
            got,
            args(&["asmw", "viz", "distance", "--width", "1600", "a.off"])
        );
        // No table for the subcommand: unchanged.
        assert_eq!(
            expand(args(&["asmw", "info", "a.off", "--config", fs])).unwrap(),
            args(&["asmw", "info", "a.off"])
        );
        std::fs::write(&f, "[describe\n").unwrap();
        assert!(expand(args(&["asmw", "--config", fs, "describe"]))
            .unwrap_err()
            .contains("c.toml"));
        assert!(expand(args(&["asmw", "--config"])).is_err());
    }
}
