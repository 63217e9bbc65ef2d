//! Logging of the binary: a level or filter, text or JSON lines on standard output, and panics
//! logged like any other error (with the request's span, so with its request id).

use tracing_subscriber::EnvFilter;
use tracing_subscriber::filter::LevelFilter;

/// How log lines are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// For people: `2026-01-01T00:00:00Z  INFO request{request_id=…}: … message key=value`.
    Text,
    /// One JSON object per line, the request's span (with `request_id`) under `span`.
    Json,
}

/// Checks a log filter: a level, or comma-separated `target=level` directives. Unlike
/// [`EnvFilter`] itself, which reads an unknown word as a target name, a misspelt level is refused.
pub fn parse_filter(text: &str) -> Result<String, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("empty log level; use error, warn, info, debug or trace".into());
    }
    for directive in text.split(',') {
        let level = directive.rsplit_once('=').map_or(directive, |(_, level)| level).trim();
        if level.parse::<LevelFilter>().is_err() {
            return Err(format!(
                "invalid log level `{level}` in `{directive}`; use off, error, warn, info, debug or trace"
            ));
        }
    }
    EnvFilter::try_new(text).map_err(|error| format!("invalid log filter `{text}`: {error}"))?;
    Ok(text.to_owned())
}

/// Installs the global subscriber for `filter` (checked by [`parse_filter`]) and `format`, and a
/// panic hook that logs panics through it. Call once, from the binary.
pub fn init(filter: &str, format: LogFormat) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let filter = EnvFilter::try_new(filter)?;
    let builder = tracing_subscriber::fmt().with_env_filter(filter);
    match format {
        LogFormat::Text => builder.with_ansi(std::io::IsTerminal::is_terminal(&std::io::stdout())).try_init()?,
        LogFormat::Json => {
            builder.json().flatten_event(true).with_current_span(true).with_span_list(false).try_init()?
        }
    }
    std::panic::set_hook(Box::new(|info| {
        let location = info.location().map(|l| format!("{}:{}", l.file(), l.line())).unwrap_or_default();
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        tracing::error!(panic = %message, %location, "panic");
    }));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_are_levels_or_directives() {
        assert_eq!(parse_filter("info").as_deref(), Ok("info"));
        assert_eq!(parse_filter(" DEBUG ").as_deref(), Ok("DEBUG"));
        assert!(parse_filter("info,tower_http=debug,airdrop_planner::api=trace").is_ok());
        for bad in ["", "loud", "info,tower_http=loud", "verbose"] {
            assert!(parse_filter(bad).is_err(), "{bad}");
        }
    }
}
