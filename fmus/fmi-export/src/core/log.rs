//! Logging through the importer's logger: the categories of the modelDescription, the [`Log`]
//! trait models write to, and [`Core`], the instance's logger with the status escalation of the
//! current call.

use crate::core::status::*;
use crate::fmi2::ffi::{fmi2CallbackLogger, fmi2ComponentEnvironment};
use crate::fmi3::ffi::{fmi3InstanceEnvironment, fmi3LogMessageCallback};
use std::ffi::CString;

/// Log categories of the modelDescription.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// `logEvents`: initialization results, releases, saturations, termination.
    Events,
    /// `logStatusWarning`.
    StatusWarning,
    /// `logStatusDiscard`.
    StatusDiscard,
    /// `logStatusError`.
    StatusError,
    /// `logStatusFatal`.
    StatusFatal,
    /// `logAll`: every message, including each call.
    All,
}

impl Category {
    /// Every category, in the order of the modelDescription.
    pub const ALL: [Category; 6] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::All,
    ];

    /// The name in the modelDescription and in fmi2SetDebugLogging / fmi3SetDebugLogging.
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::All => "logAll",
        }
    }

    /// The description in the modelDescription (FMI 2.0's status names; the FMI 3.0 writer
    /// names FMI 3.0's).
    pub fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "Events: initialization results, releases, saturations, termination"
            }
            Category::StatusWarning => "Messages of calls that return fmi2Warning",
            Category::StatusDiscard => "Messages of calls that return fmi2Discard",
            Category::StatusError => "Messages of calls that return fmi2Error",
            Category::StatusFatal => "Messages of calls that return fmi2Fatal",
            Category::All => "Every message, including each call",
        }
    }

    fn bit(self) -> u32 {
        1 << (self as u32)
    }

    /// The category of a name, if it is one.
    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// Where models send their messages. The status is escalated into the return value of the
/// current FMI call (a warning logged during fmi2DoStep makes it return fmiWarning).
pub trait Log {
    /// Log `message` with `status` (escalating the call's status) in `category`.
    fn log(&mut self, status: fmiStatus, category: Category, message: &str);

    /// An event message (fmiOK, `logEvents`).
    fn event(&mut self, message: &str) {
        self.log(fmiOK, Category::Events, message)
    }

    /// A warning (fmiWarning, `logStatusWarning`).
    fn warning(&mut self, message: &str) {
        self.log(fmiWarning, Category::StatusWarning, message)
    }

    /// Whether messages of this category reach the importer (to skip formatting otherwise).
    fn enabled(&self, category: Category) -> bool;
}

/// A [`Log`] that drops every message: for calling a model's functions directly (tests, in-process
/// use) without an importer.
pub struct NullLog;

impl Log for NullLog {
    fn log(&mut self, _status: fmiStatus, _category: Category, _message: &str) {}

    fn enabled(&self, _category: Category) -> bool {
        false
    }
}

/// The importer's logger, of the FMI version the instance was made with.
#[derive(Clone, Copy)]
enum Logger {
    V2(fmi2CallbackLogger),
    V3(fmi3LogMessageCallback),
}

/// The logging part of an instance, split from the model so that models can log while mutably
/// borrowed.
pub struct Core {
    /// The instance name.
    pub name: CString,
    logger: Logger,
    env: fmi2ComponentEnvironment,
    /// Debug logging is on (fmi2Instantiate's loggingOn, fmi2SetDebugLogging).
    pub logging_on: bool,
    categories: u32,
    /// The worst status logged during the current call.
    pub worst: fmiStatus,
}

impl Core {
    /// The logging part of an FMI 2.0 instance (fmi2Instantiate).
    pub fn new(
        name: CString,
        logger: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        logging_on: bool,
    ) -> Self {
        Self {
            name,
            logger: Logger::V2(logger),
            env,
            logging_on,
            categories: u32::MAX,
            worst: fmiOK,
        }
    }

    /// The logging part of an FMI 3.0 instance (fmi3InstantiateCoSimulation).
    pub fn new3(
        name: CString,
        logger: fmi3LogMessageCallback,
        env: fmi3InstanceEnvironment,
        logging_on: bool,
    ) -> Self {
        Self {
            logger: Logger::V3(logger),
            ..Self::new(name, None, env, logging_on)
        }
    }

    /// fmi2SetDebugLogging, fmi3SetDebugLogging: `on` with the named categories.
    pub fn set_categories(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        let mut bits = 0u32;
        for n in names {
            match Category::from_name(n) {
                Some(c) => bits |= c.bit(),
                None => return Err(format!("unknown log category \"{n}\"")),
            }
        }
        self.logging_on = on;
        if names.is_empty() {
            self.categories = u32::MAX;
        } else if on {
            // loggingOn with named categories: exactly those are enabled.
            self.categories = bits;
        } else {
            self.categories &= !bits;
        }
        Ok(())
    }

    /// Log an error of the current call (always forwarded) and escalate.
    pub fn error(&mut self, message: &str) {
        self.log(fmiError, Category::StatusError, message)
    }
}

impl Log for Core {
    fn log(&mut self, status: fmiStatus, category: Category, message: &str) {
        if status > self.worst {
            self.worst = status;
        }
        // Errors and fatal errors always reach the importer; everything else only while debug
        // logging is on and its category is enabled.
        let forced = status >= fmiError;
        if !forced && !self.enabled(category) {
            return;
        }
        match self.logger {
            Logger::V2(Some(logger)) => {
                // The message argument is a printf format (FMI 2.0, 2.1.5): a literal '%' is
                // doubled.
                let text = message.replace('\0', " ").replace('%', "%%");
                let (Ok(cat), Ok(msg)) = (CString::new(category.name()), CString::new(text)) else {
                    return;
                };
                // SAFETY: the logger was given by the importer at instantiation and must stay
                // valid for the instance's lifetime (FMI 2.0, 2.1.5); both strings live until the
                // call returns and the format contains no directive that would read a variadic
                // argument.
                unsafe {
                    logger(
                        self.env,
                        self.name.as_ptr(),
                        status,
                        cat.as_ptr(),
                        msg.as_ptr(),
                    );
                }
            }
            Logger::V3(Some(logger)) => {
                // FMI 3.0's message is plain text, not a format.
                let text = message.replace('\0', " ");
                let (Ok(cat), Ok(msg)) = (CString::new(category.name()), CString::new(text)) else {
                    return;
                };
                // SAFETY: the logger was given by the importer at instantiation and must stay
                // valid for the instance's lifetime (FMI 3.0, fmi3LogMessageCallback); both
                // strings live until the call returns.
                unsafe { logger(self.env, status, cat.as_ptr(), msg.as_ptr()) }
            }
            Logger::V2(None) | Logger::V3(None) => {}
        }
    }

    fn enabled(&self, category: Category) -> bool {
        self.logging_on && (self.categories & (category.bit() | Category::All.bit())) != 0
    }
}
