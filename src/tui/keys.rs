//! Key bindings: one table, used both to map key events and to print the help overlay.
use super::app::Action;
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// The keys and what they do, as the help overlay lists them.
pub const HELP: [(&str, &str); 24] = [
    (
        "space",
        "one step (dt = 5 ms / one equilibrium / one QP iteration)",
    ),
    (
        "r",
        "run / pause (QP: until D < 0.05 cm; formants: to the loop's stop)",
    ),
    ("← →", "select a muscle unit"),
    ("+ −", "change its activation by 0.05 (clamped to [0, 1])"),
    ("0", "all activations to zero"),
    ("d", "toggle static / dynamic mode"),
    (
        "t",
        "cycle the target: 5 demo gestures, vowels /a i u e o/, off",
    ),
    (
        "T",
        "target from a 12-point CSV file (type its path, Enter)",
    ),
    (
        "c",
        "controller: manual / QP / feedback / ff / integrated / formants",
    ),
    (
        "f",
        "next vowel mean as formant target (F1, F2); formants controller",
    ),
    (
        "F",
        "type a formant target: F1,F2[,F3] Hz or a vowel (a, hillenbrand/ɑ)",
    ),
    (
        "v",
        "F1–F2 panel on / off (hull, means, current point, target)",
    ),
    ("s", "start / stop recording to recordings/tui-*.rrd"),
    (
        "u",
        "speak mode on / off: type an utterance (a i u e o k g t d), Enter",
    ),
    (
        "e",
        "speak mode: type another utterance (Enter says, Esc cancels)",
    ),
    (
        "1–4",
        "speak mode: say an example: a i u e o / a k a / a t a / o k o",
    ),
    (
        "w",
        "speak mode: write the finished utterance as recordings/speak-*.wav",
    ),
    ("a", "acoustics on / off (formants, area function)"),
    ("m", "muscle set: all / extrinsic (others forced to 0)"),
    ("p", "apply / remove a 5 N downward force on the jaw"),
    ("?", "this help"),
    ("q", "quit"),
    ("Ctrl-C", "quit"),
    ("Esc", "close help"),
];

/// The key hints of the status line.
pub const HINTS: &str =
    " ? help  q quit  space step  r run  ←→ unit  +− act  d mode  t/T target  f/F formant  c ctrl  a acoust  u speak";

/// The key hints of the status line in speak mode.
pub const SPEAK_HINTS: &str =
    " ? help  q quit  u leave  e type  1–4 pick  space 5 ms step  r run  w write WAV";

/// The action of key `k`, if it has one.
pub fn action(k: &KeyEvent) -> Option<Action> {
    if k.kind == KeyEventKind::Release {
        return None;
    }
    if k.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(k.code, KeyCode::Char('c')).then_some(Action::Quit);
    }
    Some(match k.code {
        KeyCode::Char(' ') => Action::Step,
        KeyCode::Char('r') => Action::ToggleRun,
        KeyCode::Left => Action::Prev,
        KeyCode::Right => Action::Next,
        KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Up => Action::Inc,
        KeyCode::Char('-') | KeyCode::Char('_') | KeyCode::Down => Action::Dec,
        KeyCode::Char('0') => Action::Zero,
        KeyCode::Char('d') => Action::ToggleMode,
        KeyCode::Char('t') => Action::CycleTarget,
        KeyCode::Char('T') => Action::OpenPrompt,
        KeyCode::Char('f') => Action::CycleFormant,
        KeyCode::Char('F') => Action::OpenFormantPrompt,
        KeyCode::Char('v') => Action::TogglePlane,
        KeyCode::Char('s') => Action::ToggleRecord,
        KeyCode::Char('m') => Action::ToggleMuscles,
        KeyCode::Char('c') => Action::CycleController,
        KeyCode::Char('a') => Action::ToggleAcoustics,
        KeyCode::Char('p') => Action::TogglePerturb,
        KeyCode::Char('?') | KeyCode::Char('h') => Action::ToggleHelp,
        KeyCode::Esc => Action::ToggleHelp,
        KeyCode::Char('q') => Action::Quit,
        KeyCode::Char('u') => Action::ToggleSpeak,
        KeyCode::Char('e') => Action::OpenUtterancePrompt,
        KeyCode::Char('w') => Action::WriteWav(None),
        KeyCode::Char(c @ '1'..='4') => Action::SpeakExample(c as usize - '1' as usize),
        _ => return None,
    })
}

/// A key while the prompt is open (target file or formant target): edits the typed text; Enter
/// submits it, Esc cancels. Returns the action to apply, if any.
pub fn prompt_key(buf: &mut String, k: &KeyEvent) -> Option<Action> {
    if k.kind == KeyEventKind::Release {
        return None;
    }
    match k.code {
        KeyCode::Enter => Some(Action::SubmitPrompt(std::mem::take(buf))),
        KeyCode::Esc => Some(Action::ClosePrompt),
        KeyCode::Backspace => {
            buf.pop();
            None
        }
        KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => Some(Action::Quit),
        KeyCode::Char(c) => {
            buf.push(c);
            None
        }
        _ => None,
    }
}
