//! A curriculum: lessons in order with their prerequisites, and the qualifications a
//! trainee earns from passes in the records ("supply failures: both pumps and pump failure
//! at 40 s passed on a first attempt, each within 90 days").
//!
//! ```toml
//! title = "TVC operator course"
//!
//! [[lessons]]
//! id = "ignition"
//! file = "lesson-flight-ignition.toml"     # beside the curriculum, or a path
//!
//! [[lessons]]
//! id = "both-pumps"
//! file = "lesson-both-pumps-fail.toml"
//! requires = ["ignition"]
//!
//! [[qualifications]]
//! name = "supply failures"
//! lessons = ["both-pumps", "pump-failure-at-40s"]
//! first_attempt = true
//! within_days = 90
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::store::{Outcome, Override};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurriculum {
    title: String,
    #[serde(default)]
    lessons: Vec<RawLesson>,
    #[serde(default)]
    qualifications: Vec<RawQualification>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLesson {
    id: String,
    file: PathBuf,
    #[serde(default)]
    requires: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQualification {
    name: String,
    lessons: Vec<String>,
    #[serde(default)]
    first_attempt: bool,
    within_days: Option<u32>,
    #[serde(default)]
    official: bool,
}

/// A lesson of the curriculum.
#[derive(Debug, Clone, PartialEq)]
pub struct CourseLesson {
    /// Its id in the curriculum.
    pub id: String,
    /// Its file.
    pub file: PathBuf,
    /// Its title (from the file: the records know lessons by title).
    pub title: String,
    /// The ids it requires passed first.
    pub requires: Vec<String>,
}

/// A qualification and the passes it asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct Qualification {
    /// Its name.
    pub name: String,
    /// The lessons (ids) each to be passed.
    pub lessons: Vec<String>,
    /// Only a pass on the first attempt of a run (never rewound before the grade) counts.
    pub first_attempt: bool,
    /// A pass counts for this many days.
    pub within_days: Option<u32>,
    /// Only an official (station-signed) pass counts.
    pub official: bool,
}

/// A curriculum, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Curriculum {
    /// Its title.
    pub title: String,
    /// Its lessons, in order.
    pub lessons: Vec<CourseLesson>,
    /// Its qualifications.
    pub qualifications: Vec<Qualification>,
}

/// Where a trainee stands on a lesson.
#[derive(Debug, Clone, PartialEq)]
pub enum LessonStanding {
    /// Passed (the latest pass, RFC 3339).
    Passed(String),
    /// Open to take: its prerequisites are met (or an instructor overrode them).
    Open,
    /// Not yet: these prerequisites (ids) are not passed.
    Locked(Vec<String>),
}

/// Where a trainee stands on a qualification.
#[derive(Debug, Clone, PartialEq)]
pub enum QualStanding {
    /// Every lesson passed as asked; valid until this date (RFC 3339), if it expires.
    Qualified(Option<String>),
    /// Every lesson was passed as asked, but these passes (ids) are older than allowed.
    Expired(Vec<String>),
    /// These lessons (ids) have no pass that counts.
    NotMet(Vec<String>),
}

impl Curriculum {
    /// Read `path`; lesson files are found beside it unless absolute.
    ///
    /// # Errors
    /// The file cannot be read or parsed (its line and field named), a lesson file does
    /// not load, or an id is repeated or unknown.
    pub fn load(path: &Path) -> Result<Self, tvc_core::diag::FileError> {
        let text = std::fs::read_to_string(path).map_err(|e| tvc_core::diag::FileError {
            file: path.to_path_buf(),
            line: None,
            field: String::new(),
            message: e.to_string(),
        })?;
        let fail = |line: Option<usize>, field: &str, message: String| tvc_core::diag::FileError {
            file: path.to_path_buf(),
            line,
            field: field.to_string(),
            message,
        };
        let raw: RawCurriculum = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count().max(1));
            fail(line, "", e.message().to_string())
        })?;
        let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).map(|i| i + 1);
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        let mut lessons: Vec<CourseLesson> = Vec::new();
        for (i, l) in raw.lessons.iter().enumerate() {
            let field = format!("lessons[{i}]");
            if lessons.iter().any(|k| k.id == l.id) {
                return Err(fail(line_of(&l.id), &format!("{field}.id"), format!("{:?} is named twice", l.id)));
            }
            for r in &l.requires {
                if !lessons.iter().any(|k| &k.id == r) {
                    return Err(fail(
                        line_of(r),
                        &format!("{field}.requires"),
                        format!("{r:?} is not a lesson listed before {:?}", l.id),
                    ));
                }
            }
            let file = if l.file.is_absolute() { l.file.clone() } else { dir.join(&l.file) };
            let scenario = tvc_core::Scenario::load(&file)?;
            let Some(lesson) = scenario.lesson else {
                return Err(fail(
                    line_of(&l.id),
                    &format!("{field}.file"),
                    format!("{} is not a lesson", file.display()),
                ));
            };
            lessons.push(CourseLesson { id: l.id.clone(), file, title: lesson.title, requires: l.requires.clone() });
        }
        let mut qualifications = Vec::new();
        for (i, q) in raw.qualifications.into_iter().enumerate() {
            for id in &q.lessons {
                if !lessons.iter().any(|l| &l.id == id) {
                    return Err(fail(
                        line_of(id),
                        &format!("qualifications[{i}].lessons"),
                        format!("{id:?} is not a lesson of this curriculum"),
                    ));
                }
            }
            qualifications.push(Qualification {
                name: q.name,
                lessons: q.lessons,
                first_attempt: q.first_attempt,
                within_days: q.within_days,
                official: q.official,
            });
        }
        Ok(Self { title: raw.title, lessons, qualifications })
    }

    fn lesson(&self, id: &str) -> Option<&CourseLesson> {
        self.lessons.iter().find(|l| l.id == id)
    }

    /// The lesson whose title is `title`.
    #[must_use]
    pub fn by_title(&self, title: &str) -> Option<&CourseLesson> {
        self.lessons.iter().find(|l| l.title == title)
    }

    /// `trainee`'s standing on each lesson, in order, from their outcomes and overrides.
    #[must_use]
    pub fn lessons_for(&self, trainee: &str, outcomes: &[Outcome], overrides: &[Override]) -> Vec<LessonStanding> {
        let passed = |id: &str| -> Option<String> {
            let title = &self.lesson(id)?.title;
            outcomes
                .iter()
                .filter(|o| o.trainee == trainee && &o.lesson == title && o.passed)
                .map(|o| o.started.clone())
                .max()
        };
        self.lessons
            .iter()
            .map(|l| {
                if let Some(at) = passed(&l.id) {
                    return LessonStanding::Passed(at);
                }
                let missing: Vec<String> = l.requires.iter().filter(|r| passed(r).is_none()).cloned().collect();
                let overridden = overrides.iter().any(|o| o.trainee == trainee && o.lesson == l.title);
                if missing.is_empty() || overridden { LessonStanding::Open } else { LessonStanding::Locked(missing) }
            })
            .collect()
    }

    /// The first lesson `trainee` has not passed and may take.
    #[must_use]
    pub fn next_for(&self, trainee: &str, outcomes: &[Outcome], overrides: &[Override]) -> Option<&CourseLesson> {
        let standing = self.lessons_for(trainee, outcomes, overrides);
        self.lessons.iter().zip(standing).find(|(_, s)| *s == LessonStanding::Open).map(|(l, _)| l)
    }

    /// The prerequisites (ids) of the lesson titled `title` that `trainee` has not passed,
    /// unless an instructor overrode them; empty for a lesson not in the curriculum.
    #[must_use]
    pub fn unmet(&self, trainee: &str, title: &str, outcomes: &[Outcome], overrides: &[Override]) -> Vec<String> {
        let Some(k) = self.lessons.iter().position(|l| l.title == title) else { return Vec::new() };
        match &self.lessons_for(trainee, outcomes, overrides)[k] {
            LessonStanding::Locked(missing) => missing.clone(),
            _ => Vec::new(),
        }
    }

    /// `trainee`'s standing on each qualification at `now` (RFC 3339).
    #[must_use]
    pub fn qualifications_for(&self, trainee: &str, outcomes: &[Outcome], now: &str) -> Vec<QualStanding> {
        let rfc = &time::format_description::well_known::Rfc3339;
        let now_t = time::OffsetDateTime::parse(now, rfc).ok();
        self.qualifications
            .iter()
            .map(|q| {
                let (mut missing, mut expired, mut until) = (Vec::new(), Vec::new(), None::<time::OffsetDateTime>);
                for id in &q.lessons {
                    let Some(l) = self.lesson(id) else { continue };
                    let counting = outcomes.iter().filter(|o| {
                        o.trainee == trainee
                            && o.lesson == l.title
                            && o.passed
                            && (!q.first_attempt || o.first_attempt)
                            && (!q.official || o.official)
                    });
                    let Some(latest) = counting.filter_map(|o| time::OffsetDateTime::parse(&o.started, rfc).ok()).max()
                    else {
                        missing.push(id.clone());
                        continue;
                    };
                    if let Some(days) = q.within_days {
                        let ends = latest + time::Duration::days(i64::from(days));
                        if now_t.is_some_and(|n| n > ends) {
                            expired.push(id.clone());
                        }
                        until = Some(until.map_or(ends, |u| u.min(ends)));
                    }
                }
                if !missing.is_empty() {
                    QualStanding::NotMet(missing)
                } else if !expired.is_empty() {
                    QualStanding::Expired(expired)
                } else {
                    QualStanding::Qualified(until.and_then(|u| u.format(rfc).ok()))
                }
            })
            .collect()
    }
}
