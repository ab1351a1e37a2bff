//! `tennis-learner config`: the configuration a run of the same flags would train with, checked
//! as `local` and `run` check it, printed as a table of every setting (`docs/results/strategy.md`
//! quotes the strategy preset's, and the docs test holds it to what this prints).

use crate::train_args::TrainArgs;
use serde_json::Value;

pub fn print(args: &TrainArgs) -> anyhow::Result<()> {
    let config = args.checked_config();
    let mut rows = Vec::new();
    flatten("", &serde_json::to_value(&config)?, &mut rows);
    println!("| setting | value |\n|---|---|");
    for (setting, value) in rows {
        println!("| `{setting}` | {value} |");
    }
    Ok(())
}

/// Each leaf of `value` under its dotted path (`update.adam.learning_rate`), in alphabetical order.
fn flatten(path: &str, value: &Value, rows: &mut Vec<(String, String)>) {
    match value {
        Value::Object(fields) if !fields.is_empty() => {
            for (name, field) in fields {
                let path = if path.is_empty() { name.clone() } else { format!("{path}.{name}") };
                flatten(&path, field, rows);
            }
        }
        Value::Null => rows.push((path.to_string(), "none".to_string())),
        Value::String(text) => rows.push((path.to_string(), text.clone())),
        other => rows.push((path.to_string(), other.to_string())),
    }
}
