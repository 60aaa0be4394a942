//! What the sweep commands report about a sweep, computed once for the CLI: how many points
//! run at once by default, the counts of each state, and the points that are not done.

use crate::collect::Table;
use crate::status::{Kind, StatusReport};

/// Points at once when `--jobs` is not given: the cores over the threads per point (the
/// option, else the spec's), at least one.
pub fn default_jobs(threads: Option<usize>, spec_threads: usize, cores: usize) -> usize {
    let per_point = threads.unwrap_or(spec_threads).max(1);
    (cores / per_point).max(1)
}

/// The states in the order `colony sweep status` lists them.
pub const STATUS_ORDER: [Kind; 7] = [
    Kind::Pending,
    Kind::Interrupted,
    Kind::Queued,
    Kind::Running,
    Kind::Done,
    Kind::Failed,
    Kind::Damaged,
];

/// Each state with its number of points, in [`STATUS_ORDER`]; damaged only when a point is.
pub fn status_counts(r: &StatusReport) -> Vec<(Kind, usize)> {
    STATUS_ORDER
        .iter()
        .map(|&k| (k, r.count(k)))
        .filter(|&(k, n)| k != Kind::Damaged || n > 0)
        .collect()
}

/// Whether `colony sweep status` lists a point without `--all`: those that need a look.
pub fn needs_attention(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Failed | Kind::Running | Kind::Interrupted | Kind::Damaged
    )
}

/// The results states other than done, in the order `colony sweep collect` counts them.
pub const RESULT_STATES: [&str; 5] = ["failed", "damaged", "interrupted", "running", "pending"];

/// Rows of a results table per state: (done, each of [`RESULT_STATES`] with rows).
pub fn result_counts(t: &Table) -> (usize, Vec<(&'static str, usize)>) {
    let state = t.column("state");
    let count = |k: &str| state.map_or(0, |c| t.rows.iter().filter(|r| r[c] == k).count());
    let others = RESULT_STATES
        .iter()
        .map(|&k| (k, count(k)))
        .filter(|&(_, n)| n > 0)
        .collect();
    (count("done"), others)
}

/// A results row that is not done: its name, state and error (`?` for a missing cell).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotDone<'a> {
    pub name: &'a str,
    pub state: &'a str,
    pub error: Option<&'a str>,
}

/// The rows of a results table whose state is not `done`, in table order.
pub fn results_not_done(t: &Table) -> Vec<NotDone<'_>> {
    (0..t.rows.len())
        .filter(|&r| t.get(r, "state") != Some("done"))
        .map(|r| NotDone {
            name: t.get(r, "name").unwrap_or("?"),
            state: t.get(r, "state").unwrap_or("?"),
            error: t.get(r, "error"),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::status::PointStatus;

    #[test]
    fn jobs_share_the_cores() {
        assert_eq!(default_jobs(None, 2, 8), 4);
        assert_eq!(default_jobs(Some(3), 2, 8), 2);
        assert_eq!(default_jobs(Some(0), 2, 8), 8);
        assert_eq!(default_jobs(None, 16, 8), 1);
    }

    #[test]
    fn status_counts_show_damaged_only_when_there_is_one() {
        let p = |kind| PointStatus {
            index: 0,
            name: "p".into(),
            kind,
            detail: String::new(),
            attempts: 1,
        };
        let mut r = StatusReport {
            name: "s".into(),
            points: vec![p(Kind::Done), p(Kind::Done), p(Kind::Failed)],
            slurm_note: None,
        };
        let c = status_counts(&r);
        assert_eq!(c.len(), 6);
        assert_eq!(c[0], (Kind::Pending, 0));
        assert_eq!(c[4], (Kind::Done, 2));
        assert_eq!(c[5], (Kind::Failed, 1));
        r.points.push(p(Kind::Damaged));
        assert_eq!(status_counts(&r)[6], (Kind::Damaged, 1));
        assert!(needs_attention(Kind::Damaged) && !needs_attention(Kind::Pending));
    }

    #[test]
    fn results_rows_not_done_are_named() {
        let row = |v: [&str; 3]| v.iter().map(|s| s.to_string()).collect();
        let t = Table {
            columns: vec!["name".into(), "state".into(), "error".into()],
            rows: vec![
                row(["a", "done", ""]),
                row(["b", "failed", "blew up"]),
                row(["c", "pending", ""]),
                row(["d", "done", ""]),
            ],
        };
        assert_eq!(result_counts(&t), (2, vec![("failed", 1), ("pending", 1)]));
        let left = results_not_done(&t);
        assert_eq!(
            left,
            vec![
                NotDone {
                    name: "b",
                    state: "failed",
                    error: Some("blew up")
                },
                NotDone {
                    name: "c",
                    state: "pending",
                    error: None
                },
            ]
        );
        let bare = Table {
            columns: vec!["x".into()],
            rows: vec![row(["1", "", ""])],
        };
        assert_eq!(result_counts(&bare), (0, vec![]));
        assert_eq!(results_not_done(&bare)[0].name, "?");
    }
}
