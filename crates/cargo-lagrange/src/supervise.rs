//! One supervisor for child processes that work through numbered items (models to derive, fuzz
//! cases), so that one item that hangs or crashes its process fails alone.
//!
//! The child appends a JSON line `{"started": i, …}` to a results file before item `i` and
//! `{"done": i, …}` after it, flushed each time. The supervisor reads the lines as they come;
//! it stops a child that spends longer than the timeout on one item (a hang), notes one that
//! exits during an item (a crash), and starts a new child after that item. The child's
//! standard output is discarded (Symbolica prints its licence banner there) and its standard
//! error is kept for the report of a crash.

use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

/// What the supervisor reports of an item.
#[derive(Debug)]
pub enum Report<'a> {
    /// The child started item `index`; the line it wrote.
    Started(usize, &'a serde_json::Value),
    /// The child finished item `index`; the line it wrote.
    Done(usize, &'a serde_json::Value),
    /// The child was stopped, or stopped, during item `index`.
    Stopped(usize, Stop),
}

/// How a child ended during an item.
#[derive(Debug)]
pub enum Stop {
    /// It exited (an abort, a signal, or an early exit) with this status and the last lines of
    /// its standard error.
    Crashed {
        /// Its exit status.
        status: ExitStatus,
        /// The last lines of its standard error, joined by ` | `.
        stderr: String,
    },
    /// It spent longer than the timeout on the item and was killed.
    TimedOut(Duration),
}

/// The bounds of a supervision.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// The longest a child may spend on one item.
    pub timeout: Duration,
    /// When to stop altogether, if ever: the items not finished by then are not reported.
    pub deadline: Option<Instant>,
}

/// Kills the child however the supervisor leaves (an error while reporting, say).
struct Running(std::process::Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Runs children (`command(first, results)`: work through the items from `first` on, appending
/// the protocol's lines to `results`) until each of the `count` items is reported done or
/// stopped, or the deadline passes. Returns how many items were reported.
///
/// # Errors
///
/// A child that cannot be started, a line that is not the protocol's, an item reported out of
/// order, and any error of `report`.
pub fn supervise(
    command: impl Fn(usize, &Path) -> Command,
    count: usize,
    limits: Limits,
    report: &mut dyn FnMut(Report<'_>) -> Result<()>,
) -> Result<usize> {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let mut next = 0;
    while next < count {
        let unique = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let stem = std::env::temp_dir().join(format!("lagrange-child-{}-{unique}", std::process::id()));
        let (results, stderr) = (stem.with_extension("jsonl"), stem.with_extension("stderr"));
        let outcome = run_child(&command, next, count, limits, &results, &stderr, report);
        let _ = std::fs::remove_file(&results);
        let _ = std::fs::remove_file(&stderr);
        match outcome? {
            ChildEnd::Finished(reached) => next = reached,
            ChildEnd::Stopped(index, stop) => {
                report(Report::Stopped(index, stop))?;
                next = index + 1;
            }
            ChildEnd::Deadline(reached) => return Ok(reached),
        }
    }
    Ok(next)
}

/// How one child's run ended.
enum ChildEnd {
    /// Every item up to this one (exclusive) is reported.
    Finished(usize),
    /// The child ended during this item.
    Stopped(usize, Stop),
    /// The deadline passed with the items up to this one reported.
    Deadline(usize),
}

/// One child from item `first`: its lines reported as they come, until it has done every item,
/// ends during one, or the deadline passes.
fn run_child(
    command: &impl Fn(usize, &Path) -> Command,
    first: usize,
    count: usize,
    limits: Limits,
    results: &Path,
    stderr: &Path,
    report: &mut dyn FnMut(Report<'_>) -> Result<()>,
) -> Result<ChildEnd> {
    std::fs::write(results, "").with_context(|| format!("creating {}", results.display()))?;
    let stderr_file = std::fs::File::create(stderr).with_context(|| format!("creating {}", stderr.display()))?;
    let spawned = command(first, results).stdin(Stdio::null()).stdout(Stdio::null()).stderr(stderr_file).spawn();
    let mut child = Running(spawned.context("starting a child process")?);
    // Read as it grows: only the new bytes each time.
    let mut reader = std::fs::File::open(results).with_context(|| format!("opening {}", results.display()))?;
    let mut pending: Vec<u8> = Vec::new();
    let (mut next, mut current): (usize, Option<(usize, Instant)>) = (first, None);
    loop {
        // Whether it exited is asked before its results are read, so that nothing it wrote
        // before exiting is missed.
        let exited = child.0.try_wait()?;
        std::io::Read::read_to_end(&mut reader, &mut pending)
            .with_context(|| format!("reading {}", results.display()))?;
        // Only whole lines: the child may be writing the last one.
        let whole = pending.iter().rposition(|&byte| byte == b'\n').map_or(0, |end| end + 1);
        let lines: Vec<u8> = pending.drain(..whole).collect();
        for line in String::from_utf8_lossy(&lines).lines() {
            let value: serde_json::Value =
                serde_json::from_str(line).with_context(|| format!("reading a child's results: {line}"))?;
            let field = |key: &str| value.get(key).and_then(serde_json::Value::as_u64).map(|index| index as usize);
            match (field("started"), field("done")) {
                (Some(index), _) if index == next => {
                    current = Some((index, Instant::now()));
                    report(Report::Started(index, &value))?;
                }
                (None, Some(index)) if Some(index) == current.map(|(started, _)| started) => {
                    current = None;
                    next = index + 1;
                    report(Report::Done(index, &value))?;
                }
                _ => bail!("a child's result out of order (item {next} expected): {line}"),
            }
        }
        if next >= count {
            return Ok(ChildEnd::Finished(next));
        }
        if let Some(status) = exited {
            let text = std::fs::read_to_string(stderr).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(6).collect::<Vec<_>>().into_iter().rev().collect();
            let index = current.map_or(next, |(index, _)| index);
            return Ok(ChildEnd::Stopped(index, Stop::Crashed { status, stderr: tail.join(" | ") }));
        }
        if let Some((index, since)) = current {
            if since.elapsed() > limits.timeout {
                return Ok(ChildEnd::Stopped(index, Stop::TimedOut(since.elapsed())));
            }
        }
        if limits.deadline.is_some_and(|deadline| Instant::now() > deadline) {
            return Ok(ChildEnd::Deadline(next));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for `child` until `timeout` has passed since `started`: its exit status, or `None`
/// when it was still running then and has been killed. For a child that does one thing (a peer
/// of the benchmark, a compiled program).
///
/// # Errors
///
/// When the child's status cannot be asked.
pub fn wait_bounded(
    child: &mut std::process::Child,
    timeout: Duration,
    started: Instant,
) -> Result<Option<ExitStatus>> {
    loop {
        if let Some(status) = child.try_wait()? {
            return Ok(Some(status));
        }
        if started.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Ok(None);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
