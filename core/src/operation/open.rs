//! Opening a session on what the user named: an embedded configuration, a parameter file or
//! a scenario (a lesson among them). One function for every face and command, so that
//! `tvc`, `tvc run` and `tvc-gui` read a name the same way and refuse a bad file with the
//! same words.

use std::path::Path;

use crate::diag::FileError;
use crate::diag::overrides::Override;
use crate::operation::scenario::Scenario;
use crate::operation::session::Session;
use crate::params::Params;
use crate::sim::engine::EngineConfig;

/// What a command line named, read and validated.
#[derive(Debug, Clone)]
pub enum Opening {
    /// A scenario file (a lesson is one).
    Scenario(Box<Scenario>),
    /// A configuration, on its own default controller (the ILCU on the PQM-1 stand, the
    /// FLCU elsewhere).
    Config {
        /// Its parameters.
        params: Box<Params>,
        /// As the user named it: an embedded name or a file's path.
        name: String,
    },
}

impl Opening {
    /// Read what was named: the scenario when there is one, else the configuration (an
    /// embedded name or a parameter file), else `default_config`.
    ///
    /// # Errors
    /// The file cannot be read or is invalid (file, line and field), or no configuration has
    /// that name.
    pub fn resolve(config: Option<&str>, scenario: Option<&Path>, default_config: &str) -> Result<Self, FileError> {
        Self::resolve_with(config, scenario, default_config, &[])
    }

    /// [`Opening::resolve`] with `--set` overrides: a scenario's fields and its
    /// configuration's (`params.…`), or, for a configuration alone, its fields (`params.…`).
    ///
    /// # Errors
    /// As [`Opening::resolve`], and an override that does not fit or breaks a rule; one that
    /// names a scenario's field when no scenario is opened.
    pub fn resolve_with(
        config: Option<&str>,
        scenario: Option<&Path>,
        default_config: &str,
        overrides: &[Override],
    ) -> Result<Self, FileError> {
        match scenario {
            Some(path) => Ok(Opening::Scenario(Box::new(Scenario::load_with(path, overrides)?))),
            None => {
                let name = config.unwrap_or(default_config);
                let mut of_params = Vec::new();
                for o in overrides {
                    of_params.push(o.under("params").ok_or_else(|| FileError {
                        file: name.into(),
                        line: None,
                        field: o.path().to_string(),
                        message: format!("--set {o}: no scenario is opened, so only `params.…` fields can be set"),
                    })?);
                }
                let params = Params::resolve_with(name, None, &of_params)?;
                Ok(Opening::Config { params: Box::new(params), name: name.to_string() })
            }
        }
    }

    /// A scenario's randomised failure times drawn with `seed` (nothing else changes).
    #[must_use]
    pub fn with_seed(self, seed: u64) -> Self {
        match self {
            Opening::Scenario(s) => Opening::Scenario(Box::new(s.with_seed(seed))),
            other => other,
        }
    }

    /// Whether it is a scenario whose failure times are drawn at random.
    #[must_use]
    pub fn is_randomised(&self) -> bool {
        matches!(self, Opening::Scenario(s) if s.is_randomised())
    }

    /// How the configuration is named in a saved session and the preferences.
    #[must_use]
    pub fn config_name(&self) -> String {
        match self {
            Opening::Scenario(s) => s.params_source.clone(),
            Opening::Config { name, .. } => name.clone(),
        }
    }

    /// A session on it. A lesson opens for the trainee (the operator's scripted answer
    /// removed) unless `answer` keeps the model answer to show it.
    #[must_use]
    pub fn session(&self, answer: bool) -> Session {
        match self {
            Opening::Scenario(s) if answer => Session::from_scenario(s),
            Opening::Scenario(s) => Session::from_scenario(&s.for_trainee()),
            Opening::Config { params, name } => {
                let kind = params.lcu.default_controller;
                let mut session = Session::new(EngineConfig::new((**params).clone()).controller(kind));
                // A saved session names the configuration as it was opened (a file's path
                // loads again; the parameters' own name may not).
                session.set_params_source(name);
                session
            }
        }
    }
}
