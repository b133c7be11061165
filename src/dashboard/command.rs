//! Everything the operator can ask of the dashboard: the messages the keys produce and the
//! state's update takes.

use crate::twin::actions::Action;
use crate::twin::faults::Contact;

/// Which speed profile the cycles run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfileChoice {
    /// The scenario's own profile.
    Scenario,
    /// The paper's trapezoid at this demand speed, rpm.
    Paper(f64),
}

/// Everything the operator can ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Pause or resume.
    TogglePause,
    /// Advance [`super::app::SINGLE_STEP_S`] (while paused).
    Step,
    /// Next speed multiplier.
    Faster,
    /// Previous speed multiplier.
    Slower,
    /// As fast as possible, or back to the last multiplier.
    ToggleMax,
    /// Restart the current cycle from standstill with the scenario's faults and actions.
    Restart,
    /// Switch profile (restarts).
    Profile(ProfileChoice),
    /// Run cycles back to back, extend then retract.
    ToggleContinuous,
    /// An operator action on the twin (fault injection or clearing).
    Act(Action),
    /// One more step of jam at a contact; past full severity, a seizure.
    Jam(Contact),
    /// Clear the family of the last injected fault.
    ClearLast,
    /// Scroll the event log back (positive) or forward (negative) by that many lines.
    ScrollLog(i32),
    /// Back to the newest events.
    FollowLog,
    /// Acknowledge the alarms shown now: the banner stops calling for attention until a new
    /// one rises.
    Acknowledge,
    /// Arm or disarm freezing the plots when an alarm rises; release plots that are frozen.
    ToggleFreeze,
    /// Save the plotted window as CSV and the screen as text, named by the session time.
    Snapshot,
    /// Start recording to a new file named by the session time, or stop and save the recording.
    ToggleRecording,
    /// Open the scenario picker on the scenario folder.
    OpenPicker,
    /// Move the picker's selection by this many entries.
    PickerStep(i32),
    /// Load the picked scenario and start it.
    PickerChoose,
    /// Close the picker without loading.
    ClosePicker,
    /// Show or hide the help overlay.
    ToggleHelp,
    /// Show or hide the event log on the whole screen, every line in full.
    ToggleLog,
    /// Leave.
    Quit,
    /// Stop the process as Ctrl-Z does in a shell, the terminal restored; `fg` brings the
    /// dashboard back. The event loop, which owns the terminal, carries it out.
    Suspend,
}
