//! `titan-sim inspect`: what an MCAP recording holds, before opening it in Foxglove.

use std::io::Write;

use anyhow::Result;
use titan_sim::record::{McapInfo, inspect};

use crate::cli::InspectArgs;
use crate::input::BadInput;

/// Prints the channels of the recording with schema names, message counts and time spans.
pub fn run(args: &InspectArgs) -> Result<()> {
    let info = inspect(&args.file).map_err(|e| BadInput(e.to_string()))?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &info)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &args.file.display().to_string(), &info)?;
    }
    Ok(())
}

fn seconds(ns: Option<u64>) -> String {
    ns.map_or_else(|| "-".to_owned(), |t| format!("{:.3}", t as f64 * 1e-9))
}

fn write_table(out: &mut impl Write, name: &str, info: &McapInfo) -> std::io::Result<()> {
    writeln!(
        out,
        "{name}: {:.2} MB, {} messages on {} channels, {} s to {} s (simulation time){}",
        info.bytes as f64 / 1e6,
        info.message_count,
        info.channels.len(),
        seconds(info.start_ns),
        seconds(info.end_ns),
        if info.library.is_empty() {
            String::new()
        } else {
            format!(", written by {}", info.library)
        }
    )?;
    let w = info
        .channels
        .iter()
        .map(|c| c.topic.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let ws = info
        .channels
        .iter()
        .map(|c| c.schema_name.len())
        .max()
        .unwrap_or(6)
        .max(6);
    writeln!(
        out,
        "  {:<w$}  {:<ws$}  {:<8}  {:>9}  {:>11}  {:>11}",
        "topic", "schema", "encoding", "messages", "start_s", "end_s"
    )?;
    for c in &info.channels {
        writeln!(
            out,
            "  {:<w$}  {:<ws$}  {:<8}  {:>9}  {:>11}  {:>11}",
            c.topic,
            c.schema_name,
            c.message_encoding,
            c.message_count,
            seconds(c.start_ns),
            seconds(c.end_ns)
        )?;
    }
    if !info.indexed {
        writeln!(
            out,
            "  (no index: counted by reading every message; the file may be incomplete)"
        )?;
    }
    Ok(())
}
