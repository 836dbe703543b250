//! The command language's forms, one table: what the help shows (the consoles' `?`, the
//! book's reference) and an example of each, which the tests parse and read back, so the
//! help never names a form the parser does not take.

/// One form of the command language: how it is written (what the help shows) and a line of
/// it (which the tests parse, so the help cannot name a form the parser does not take).
#[derive(Debug, Clone, Copy)]
pub struct Form {
    /// The form: words, `CH`/`A`/`T` for what is filled in, `[…]` for what may be left out.
    pub syntax: &'static str,
    /// A line of this form.
    pub example: &'static str,
}

/// The command language, form by form, in the order the help lists them.
pub const FORMS: &[Form] = &[
    Form { syntax: "step|hold CH A [offset]", example: "step pitch 1" },
    Form { syntax: "sine|square CH A F [offset]", example: "sine yaw 0.5 2" },
    Form { syntax: "pulse CH A WIDTH [offset]", example: "pulse pitch 1 0.2" },
    Form { syntax: "nudge CH D", example: "nudge pitch 0.5" },
    Form { syntax: "controller ilcu|flcu|flp|open_loop", example: "controller flcu" },
    Form { syntax: "next controller [open_loop]", example: "next controller" },
    Form { syntax: "supply hpu|ghu|ghu_accumulator", example: "supply ghu" },
    Form { syntax: "next supply", example: "next supply" },
    Form { syntax: "tm tilt|rock N", example: "tm tilt 1" },
    Form { syntax: "next tm tilt|rock", example: "next tm rock" },
    Form { syntax: "pump a|b fail|restore", example: "pump a fail" },
    Form { syntax: "toggle pump a|b", example: "toggle pump b" },
    Form {
        syntax: "xducer tilt|rock position|pressure 1-3 fail_zero|hard_over|stuck|ok",
        example: "xducer tilt position 2 hard_over",
    },
    Form { syntax: "freeze", example: "freeze" },
    Form { syntax: "resume", example: "resume" },
    Form { syntax: "toggle freeze", example: "toggle freeze" },
    Form { syntax: "reset", example: "reset" },
    Form { syntax: "rate F (0.01 to 10) | max", example: "rate 0.5" },
    Form { syntax: "motor T", example: "motor 2" },
    Form { syntax: "record [FILE]", example: "record" },
    Form { syntax: "stop", example: "stop" },
    Form { syntax: "toggle record", example: "toggle record" },
    Form { syntax: "ack", example: "ack" },
    Form { syntax: "save FILE.toml (replayable scenario)", example: "save run.toml" },
    Form { syntax: "load FILE.toml (back to where it was saved)", example: "load run.toml" },
    Form { syntax: "cancel load", example: "cancel load" },
    Form { syntax: "snapshot NAME", example: "snapshot before" },
    Form { syntax: "restore NAME", example: "restore before" },
    Form { syntax: "debrief", example: "debrief" },
    Form { syntax: "rewind T (to the latest automatic point, every 5 s, at or before T)", example: "rewind 10" },
    Form {
        syntax: "arm FAULT [at T | when SIGNAL above|below V | on alarm NAME | on ack | on operator ACTION] [delay D] [every]",
        example: "arm pump a fail at 5 delay 1",
    },
    Form { syntax: "armed", example: "armed" },
    Form { syntax: "disarm ID", example: "disarm 1" },
    Form { syntax: "start (a lesson, from its briefing)", example: "start" },
    Form { syntax: "note TEXT", example: "note the trainee hesitated" },
    Form { syntax: "in review: seek T", example: "seek 12" },
    Form { syntax: "mark next|prev (. ,)", example: "mark next" },
];

/// The command language on one line, for help screens: the forms joined by ` · `.
#[must_use]
pub(crate) fn help() -> &'static str {
    static HELP: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HELP.get_or_init(|| FORMS.iter().map(|f| f.syntax).collect::<Vec<_>>().join(" · "))
}
