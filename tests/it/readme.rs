//! README's examples, true by construction: every `curl` example in README.md is run against the
//! real binary and its answer compared with the output README shows for it.
//!
//! # What an example is
//!
//! An indented line `    curl -s URL [-H 'name: value']... [-d 'BODY' | --data-binary @FILE]`,
//! its quoted body possibly running over the following indented lines until the closing quote
//! (the four spaces of Markdown indentation are removed from each). The URL is
//! `localhost:8080/...`, quoted or not; the host is replaced by the test server's. Like curl,
//! it is a POST when it has a body (`@FILE` relative to the repository root, sent as it is), a
//! GET otherwise, with `accept: */*` and, for a body, the form `content-type` unless `-H` says
//! otherwise.
//!
//! # What it is compared with
//!
//! - A trailing comment that is JSON (`curl -s localhost:8080/healthz  # {"status":"ok"}`; prose
//!   after the JSON value is ignored). A prose comment checks nothing but the status.
//! - Otherwise the next fenced block after the command, before the next `curl` or heading. An
//!   example without one only has to answer 2xx.
//! - The status: the `status` of a problem document (an object with a numeric `status` and a
//!   `title`), otherwise any 2xx.
//! - The body by the answer's `content-type`: JSON (also problem+json and GeoJSON) as JSON;
//!   NDJSON line by line, each line as JSON; CSV line by line, the fields split at commas,
//!   numbers to the tolerance below and everything else (the header) exactly; any other text line
//!   by line, exactly.
//!
//! # The comparison, and how README elides
//!
//! - Numbers agree to 1e-9 relative (1e-12 absolute near zero); strings, booleans and null
//!   exactly; a value of another type is a mismatch. Not byte for byte, because another
//!   processor's C library may round a transcendental function the other way in the last bit
//!   (glibc picks FMA or generic code at run time), and an integration carries that on. Yet
//!   1e-9 is safe by far: with the tolerance at zero, every number README shows is the answer to
//!   the last digit, on the machine that wrote it and with glibc's generic paths forced
//!   (`GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F`, which CI also runs), except two
//!   `7.0` that README rounds from 7.000000000000003.
//! - Objects: every member README shows must be in the answer and agree, and a member of the
//!   answer that README does not show is a mismatch, unless the object is *open*: it has a
//!   member named `"..."` (whatever its value: `"..."`, `"as /v1/impact"`, ...; the member
//!   itself is not compared) or a member whose value is the string `"..."` (that member must be
//!   in the answer, its value is not compared). `{"...": "as /v1/impact"}` is thus any object.
//! - Arrays: the same length, element by element, unless the last element shown is `"..."` or
//!   an object whose only member is `"..."`: then the shown elements are a prefix of the answer's,
//!   and if that member's value reads `"N more..."` exactly N more elements must follow.
//! - Lines (CSV, NDJSON, text): a line `...` between shown lines means lines elided; the lines
//!   before it are the answer's first lines, those after it its last lines. Without one, the
//!   answer has exactly the lines shown.
//!
//! Every mismatch names the README line of the example and of its output block, the JSON pointer
//! (or answer line and CSV column) and both values. Fenced blocks that follow no example cannot
//! be checked and are listed on standard error.

use std::path::Path;

use axum::http::Method;
use serde_json::Value;

use crate::support::Reply;
use crate::support::client::{self, Client};
use crate::support::server::Server;

const README: &str = include_str!("../../README.md");

/// The relative and absolute tolerances of numbers.
const RELATIVE: f64 = 1e-9;
const ABSOLUTE: f64 = 1e-12;

/// One curl example of README.
#[derive(Default)]
struct Example {
    /// Its 1-based line in README.
    line: usize,
    method: Method,
    path: String,
    headers: Vec<(String, String)>,
    body: Option<Vec<u8>>,
    expected: Option<Expected>,
}

/// What README says an example answers.
enum Expected {
    /// A JSON trailing comment.
    Comment(Value),
    /// A fenced block: its 1-based line (the opening fence) and its text.
    Block { line: usize, text: String },
}

#[test]
fn every_readme_example_answers_what_readme_shows() {
    let (examples, mut failures, orphans) = examples(README);
    for line in &orphans {
        eprintln!("note: README.md:{line}: a fenced block that follows no curl example is not checked");
    }
    // The terrain examples are of the real models in the tests' data.
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain");
    let server = Server::start(&["--terrain", models.to_str().expect("a UTF-8 path")]);
    let compared = examples.iter().filter(|e| e.expected.is_some()).count();
    for example in &examples {
        let mismatches = match send(&server.address, example) {
            Ok(response) => check(example, &response),
            Err(error) => vec![format!("no answer: {error}")],
        };
        if !mismatches.is_empty() {
            let block = match &example.expected {
                Some(Expected::Block { line, .. }) => format!(" (output block at README.md:{line})"),
                Some(Expected::Comment(_)) => " (its comment)".to_owned(),
                None => String::new(),
            };
            let list: String = mismatches.iter().map(|m| format!("\n    {m}")).collect();
            let (line, method, path, count) = (example.line, &example.method, &example.path, mismatches.len());
            failures.push(format!("README.md:{line}: {method} {path}{block}: {count} mismatch(es){list}"));
        }
    }
    let (run, failed) = (examples.len(), failures.len());
    eprintln!("{run} examples run, {compared} compared with README's output, the others for 2xx only; {failed} failed");
    assert!(compared > 0, "no README example with an output was found: is the parser broken?");
    assert!(failures.is_empty(), "README examples that do not hold:\n{}", failures.join("\n"));
}

/// The examples of `readme`, the problems of those that cannot be parsed, and the lines of the
/// fenced blocks that follow no example.
fn examples(readme: &str) -> (Vec<Example>, Vec<String>, Vec<usize>) {
    let lines: Vec<&str> = readme.lines().collect();
    let (mut examples, mut failures, mut fences, mut claimed) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut in_fence = false;
    let mut i = 0;
    while i < lines.len() {
        if lines[i].starts_with("```") {
            if !in_fence {
                fences.push(i + 1);
            }
            in_fence = !in_fence;
        } else if !in_fence && lines[i].starts_with("    curl ") {
            match example(&lines, i) {
                Ok((example, last)) => {
                    if let Some(Expected::Block { line, .. }) = &example.expected {
                        claimed.push(*line);
                    }
                    examples.push(example);
                    i = last;
                }
                Err(error) => failures.push(format!("README.md:{}: cannot read this example: {error}", i + 1)),
            }
        }
        i += 1;
    }
    fences.retain(|line| !claimed.contains(line));
    (examples, failures, fences)
}

/// The example whose command starts at `lines[start]`, and the index of its command's last line.
fn example(lines: &[&str], start: usize) -> Result<(Example, usize), String> {
    let mut text = lines[start].trim_start().to_owned();
    let mut last = start;
    let (words, comment) = loop {
        if let Some(parsed) = shell_words(&text) {
            break parsed;
        }
        last += 1;
        let next = lines.get(last).ok_or("a quote is never closed")?;
        text.push('\n');
        text.push_str(next.strip_prefix("    ").unwrap_or(next));
    };
    let mut example = Example { line: start + 1, ..Example::default() };
    let mut words = words.into_iter().skip(1);
    while let Some(word) = words.next() {
        let mut argument = || words.next().ok_or(format!("{word} without its argument"));
        match word.as_str() {
            "-s" | "--silent" => {}
            "-H" | "--header" => {
                let header = argument()?;
                let (name, value) = header.split_once(':').ok_or(format!("header {header:?} has no colon"))?;
                example.headers.push((name.trim().to_owned(), value.trim().to_owned()));
            }
            "-d" | "--data-binary" => {
                let data = argument()?;
                example.body = Some(match data.strip_prefix('@') {
                    Some(file) => std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(file))
                        .map_err(|e| format!("cannot read {file}: {e}"))?,
                    None => data.into_bytes(),
                });
            }
            // The answer goes to a file (a plot): only its status is checked.
            "-o" | "--output" => {
                argument()?;
            }
            option if option.starts_with('-') => return Err(format!("curl option {option} is not supported")),
            url if example.path.is_empty() => {
                let rest = url.strip_prefix("http://").unwrap_or(url);
                let path = rest.strip_prefix("localhost:8080").ok_or(format!("URL {url} is not localhost:8080"))?;
                example.path = if path.is_empty() { "/".to_owned() } else { path.to_owned() };
            }
            url => return Err(format!("a second URL {url}")),
        }
    }
    if example.path.is_empty() {
        return Err("no URL".to_owned());
    }
    example.method = if example.body.is_some() { Method::POST } else { Method::GET };
    example.expected = match comment.as_deref().map(str::trim) {
        Some(comment) if comment.starts_with(['{', '[']) => {
            let mut values = serde_json::Deserializer::from_str(comment).into_iter::<Value>();
            let value = values.next().ok_or("empty comment")?;
            Some(Expected::Comment(value.map_err(|e| format!("its comment looks like JSON but is not: {e}"))?))
        }
        Some(_) => None,
        None => output_block(lines, last + 1),
    };
    Ok((example, last))
}

/// Splits a shell command into words (single and double quotes, no escapes) and its `#` comment;
/// `None` while a quote is open.
fn shell_words(text: &str) -> Option<(Vec<String>, Option<String>)> {
    let (mut words, mut word, mut quote) = (Vec::new(), None::<String>, None);
    for (at, c) in text.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.get_or_insert_with(String::new).push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                word.get_or_insert_with(String::new);
            }
            (None, '#') if word.is_none() => {
                let comment = text[at + 1..].lines().next().unwrap_or("").to_owned();
                return Some((words, Some(comment)));
            }
            (None, c) if c.is_whitespace() => words.extend(word.take()),
            (None, c) => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    quote.is_none().then_some((words, None))
}

/// The fenced block after `from`, before the next curl command or heading.
fn output_block(lines: &[&str], from: usize) -> Option<Expected> {
    let mut at = from;
    while at < lines.len() && !lines[at].starts_with("```") {
        if lines[at].starts_with("    curl ") || lines[at].starts_with('#') {
            return None;
        }
        at += 1;
    }
    let body = lines.get(at + 1..)?;
    let end = body.iter().position(|l| l.starts_with("```"))?;
    Some(Expected::Block { line: at + 1, text: body[..end].join("\n") })
}

/// Sends the example's request on a connection of its own, as curl would (with the server's
/// address as its `Host`).
fn send(address: &str, example: &Example) -> Result<Reply, Box<dyn std::error::Error>> {
    let mut headers = vec![("Accept", "*/*")];
    if example.body.is_some() {
        headers.push(("Content-Type", "application/x-www-form-urlencoded"));
    }
    headers.retain(|(name, _)| !example.headers.iter().any(|(given, _)| given.eq_ignore_ascii_case(name)));
    headers.extend(example.headers.iter().map(|(name, value)| (name.as_str(), value.as_str())));
    let body = example.body.clone().unwrap_or_default();
    let request = client::request(example.method.clone(), &example.path, &headers, body);
    Ok(Client::connect(address)?.send(request)?)
}

/// The mismatches between the answer and what README shows.
fn check(example: &Example, response: &Reply) -> Vec<String> {
    let mut out = Vec::new();
    let answer = response.text.as_str();
    let content_type = response.header("content-type").unwrap_or_default().to_ascii_lowercase();
    let shown = match &example.expected {
        Some(Expected::Comment(value)) => Some(Ok(value.clone())),
        Some(Expected::Block { text, .. }) if content_type.contains("json") && !content_type.contains("ndjson") => {
            Some(serde_json::from_str::<Value>(text).map_err(|e| format!("README's block is not JSON: {e}")))
        }
        _ => None,
    };
    let problem = match &shown {
        Some(Ok(value)) if value.get("title").is_some() => value.get("status").and_then(Value::as_u64),
        _ => None,
    };
    match problem {
        Some(status) if u64::from(response.status.as_u16()) != status => {
            out.push(format!("status: README {status} vs answer {}", response.status.as_u16()));
        }
        None if !response.status.is_success() => {
            out.push(format!("status: README 2xx vs answer {}: {}", response.status.as_u16(), clip(answer)));
        }
        _ => {}
    }
    match (&example.expected, shown) {
        (_, Some(Err(error))) => out.push(error),
        (_, Some(Ok(shown))) => match serde_json::from_str::<Value>(answer) {
            Ok(answer) => compare("", &shown, &answer, &mut out),
            Err(e) => out.push(format!("the answer ({content_type}) is not JSON: {e}: {}", clip(answer))),
        },
        (Some(Expected::Block { text, .. }), None) => {
            let kinds = [("ndjson", Kind::Ndjson), ("csv", Kind::Csv)];
            let kind = kinds.into_iter().find(|(name, _)| content_type.contains(name)).map_or(Kind::Text, |(_, k)| k);
            compare_lines(text, answer, kind, &mut out);
        }
        (_, None) => {}
    }
    out
}

/// Compares `answer` at `pointer` with what README shows there, by the conventions above.
fn compare(pointer: &str, shown: &Value, answer: &Value, out: &mut Vec<String>) {
    match (shown, answer) {
        (Value::Object(shown), Value::Object(answer)) => {
            let open = shown.iter().any(|(key, value)| key == "..." || value == "...");
            for (key, value) in shown.iter().filter(|(key, _)| *key != "...") {
                let here = member(pointer, key);
                match answer.get(key) {
                    None => out.push(format!("{here:?}: README {} vs answer: no such member", clip(value))),
                    Some(_) if value == "..." => {}
                    Some(actual) => compare(&here, value, actual, out),
                }
            }
            for (key, value) in answer.iter().filter(|(key, _)| !open && !shown.contains_key(*key)) {
                out.push(format!("{:?}: README does not show it vs answer {}", member(pointer, key), clip(value)));
            }
        }
        (Value::Array(shown), Value::Array(answer)) => {
            let more = shown.last().and_then(more_elements);
            let prefix = if more.is_some() { &shown[..shown.len() - 1] } else { &shown[..] };
            let (holds, length) = match more {
                None => (answer.len() == prefix.len(), prefix.len().to_string()),
                Some(None) => (answer.len() >= prefix.len(), format!("at least {}", prefix.len())),
                Some(Some(n)) => (answer.len() == prefix.len() + n, format!("{} + {n}", prefix.len())),
            };
            if !holds {
                out.push(format!("{pointer:?}: README {length} elements vs answer {}", answer.len()));
            }
            for (index, (shown, actual)) in prefix.iter().zip(answer).enumerate() {
                compare(&format!("{pointer}/{index}"), shown, actual, out);
            }
        }
        (shown, answer) => {
            let agree = match (shown.as_f64(), answer.as_f64()) {
                (Some(s), Some(a)) => numbers_agree(s, a),
                _ => shown == answer,
            };
            if !agree {
                out.push(format!("{pointer:?}: README {} vs answer {}", clip(shown), clip(answer)));
            }
        }
    }
}

/// The JSON pointer of member `key` of the object at `pointer`.
fn member(pointer: &str, key: &str) -> String {
    format!("{pointer}/{}", key.replace('~', "~0").replace('/', "~1"))
}

/// For an array's last shown element that says more elements follow: `Some(Some(n))` when it
/// says how many (`"N more..."`), `Some(None)` when it does not.
fn more_elements(last: &Value) -> Option<Option<usize>> {
    let note = match last {
        Value::String(s) if s == "..." => return Some(None),
        Value::Object(members) if members.len() == 1 => members.get("...")?,
        _ => return None,
    };
    let count = note.as_str().and_then(|s| s.split_once(" more")).and_then(|(n, _)| n.trim().parse().ok());
    Some(count)
}

fn numbers_agree(shown: f64, answer: f64) -> bool {
    let difference = (shown - answer).abs();
    difference <= ABSOLUTE || difference <= RELATIVE * shown.abs().max(answer.abs())
}

/// How the lines of a body are compared.
#[derive(Clone, Copy)]
enum Kind {
    Csv,
    Ndjson,
    Text,
}

/// Compares the lines of `answer` with README's, a `...` line standing for lines elided.
fn compare_lines(shown: &str, answer: &str, kind: Kind, out: &mut Vec<String>) {
    let shown: Vec<&str> = shown.lines().collect();
    let answer: Vec<&str> = answer.lines().collect();
    let (head, tail) = match shown.iter().position(|line| line.trim() == "...") {
        Some(at) => (&shown[..at], &shown[at + 1..]),
        None => (&shown[..], &[][..]),
    };
    let elided = head.len() < shown.len();
    if (elided && answer.len() < head.len() + tail.len()) || (!elided && answer.len() != shown.len()) {
        let at_least = if elided { "at least " } else { "" };
        out.push(format!("lines: README {at_least}{} vs answer {}", head.len() + tail.len(), answer.len()));
    }
    let header: Vec<&str> = answer.first().map_or(Vec::new(), |h| h.split(',').collect());
    let tail_start = answer.len().saturating_sub(tail.len()).max(head.len());
    let pairs =
        head.iter().zip(answer.iter().enumerate()).chain(tail.iter().zip(answer.iter().enumerate().skip(tail_start)));
    for (shown, (index, actual)) in pairs {
        let line = index + 1;
        match kind {
            Kind::Ndjson => match (serde_json::from_str::<Value>(shown), serde_json::from_str::<Value>(actual)) {
                (Ok(shown), Ok(actual)) => {
                    let mut mismatches = Vec::new();
                    compare("", &shown, &actual, &mut mismatches);
                    out.extend(mismatches.into_iter().map(|m| format!("line {line}: {m}")));
                }
                (Err(e), _) => out.push(format!("line {line}: README's line is not JSON ({e}): {shown}")),
                (_, Err(e)) => out.push(format!("line {line}: the answer's line is not JSON ({e}): {actual}")),
            },
            Kind::Csv if index > 0 => {
                let (s, a): (Vec<&str>, Vec<&str>) = (shown.split(',').collect(), actual.split(',').collect());
                if s.len() != a.len() {
                    out.push(format!("line {line}: README {} fields vs answer {}: {actual}", s.len(), a.len()));
                }
                for (column, (s, a)) in s.iter().zip(&a).enumerate() {
                    let agree = match (s.parse::<f64>(), a.parse::<f64>()) {
                        (Ok(s), Ok(a)) => numbers_agree(s, a),
                        _ => s == a,
                    };
                    if !agree {
                        let name = header.get(column).copied().unwrap_or("?");
                        out.push(format!("line {line}, column {name}: README {s} vs answer {a}"));
                    }
                }
            }
            _ if shown != actual => out.push(format!("line {line}: README {shown:?} vs answer {actual:?}")),
            _ => {}
        }
    }
}

/// A value or body, shortened for a message.
fn clip(value: &(impl ToString + ?Sized)) -> String {
    let text = value.to_string();
    match text.char_indices().nth(200) {
        Some((at, _)) => format!("{}...", &text[..at]),
        None => text,
    }
}
