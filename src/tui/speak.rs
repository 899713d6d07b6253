//! Speak mode, the app's side: the shipped example utterances, what the mode holds (rate, the
//! loaded utterance, its latest frame) and the actions that start, step and write an
//! utterance. The worker says it (`worker::speak`); this side only checks input and keeps the
//! frames it is sent.
use super::app::{Action, App, PromptKind};
use super::worker::{Command, SpeechFrame};
use crate::speech::plan::{check_rate_f0, parse_utterance};

/// The examples `1`–`4` pick.
pub const EXAMPLES: [&str; 4] = ["a i u e o", "a k a", "a t a", "o k o"];
/// Syllables per second of a new utterance (`glossa speak`'s default).
pub const RATE: f64 = 4.0;

/// What speak mode holds while it is on.
#[derive(Debug, Clone)]
pub struct SpeakMode {
    /// Syllables per second of the next utterance.
    pub rate: f64,
    /// The utterance loaded (phonemes separated by spaces), if any.
    pub utterance: Option<String>,
    /// The latest state the worker sent.
    pub frame: Option<SpeechFrame>,
}

impl Default for SpeakMode {
    fn default() -> Self {
        SpeakMode {
            rate: RATE,
            utterance: None,
            frame: None,
        }
    }
}

impl SpeakMode {
    /// Whether the loaded utterance has been said to its end.
    pub fn finished(&self) -> bool {
        self.frame.as_ref().is_some_and(SpeechFrame::finished)
    }
}

/// Where `w` writes the WAV of `utterance`: `recordings/speak-<phonemes joined by ->.wav`.
pub fn default_wav_path(utterance: &str) -> String {
    let name: Vec<&str> = utterance.split_whitespace().collect();
    format!("recordings/speak-{}.wav", name.join("-"))
}

impl App {
    /// Apply a speak-mode action; returns the worker commands.
    pub(super) fn apply_speak(&mut self, a: Action) -> Vec<Command> {
        match a {
            Action::ToggleSpeak => {
                if self.speak.is_some() {
                    return self.leave_speak();
                }
                self.open_utterance_prompt();
                vec![]
            }
            Action::SetSpeak(false) => self.leave_speak(),
            Action::SetSpeak(true) => {
                self.enter_speak();
                vec![]
            }
            Action::OpenUtterancePrompt => {
                self.open_utterance_prompt();
                vec![]
            }
            Action::SpeakExample(i) => match EXAMPLES.get(i) {
                Some(u) => self.say(u),
                None => {
                    self.error = Some(format!("no example {} (1–{})", i + 1, EXAMPLES.len()));
                    vec![]
                }
            },
            Action::Say(text) => self.say(&text),
            Action::SpeakRate(r) => {
                match check_rate_f0(r, super::worker::SPEAK_F0_HZ) {
                    Ok(()) => self.enter_speak().rate = r,
                    Err(e) => self.error = Some(e.to_string()),
                }
                vec![]
            }
            Action::WriteWav(path) => self.write_wav(path),
            _ => vec![],
        }
    }

    fn enter_speak(&mut self) -> &mut SpeakMode {
        if self.speak.is_none() {
            self.running = false;
        }
        self.speak.get_or_insert_with(SpeakMode::default)
    }

    fn leave_speak(&mut self) -> Vec<Command> {
        self.running = false;
        match self.speak.take() {
            Some(_) => vec![Command::SpeakEnd],
            None => vec![],
        }
    }

    fn open_utterance_prompt(&mut self) {
        self.enter_speak();
        self.prompt = Some(String::new());
        self.prompt_kind = PromptKind::Utterance;
    }

    /// Load `text` (checked here, so a typo is one error line and nothing is sent).
    fn say(&mut self, text: &str) -> Vec<Command> {
        self.prompt = None;
        self.running = false;
        let rate = self.enter_speak().rate;
        match parse_utterance(text) {
            Ok(ps) => {
                let utterance = ps.join(" ");
                let m = self.enter_speak();
                m.utterance = Some(utterance.clone());
                m.frame = None;
                vec![Command::SpeakStart { utterance, rate }]
            }
            Err(e) => {
                self.error = Some(e.to_string());
                vec![]
            }
        }
    }

    /// One step of the loaded utterance, or why there is none (it also stops a run).
    pub(super) fn speak_step(&mut self) -> Vec<Command> {
        let m = self.speak.as_ref().expect("in speak mode");
        let why = if m.utterance.is_none() {
            Some("speak mode: no utterance yet: type one (e) or pick an example (1–4)")
        } else if m.finished() {
            Some("the utterance has finished: w writes the WAV; pick or type another to say it")
        } else {
            None
        };
        match why {
            Some(w) => {
                self.running = false;
                self.error = Some(w.into());
                vec![]
            }
            None => vec![Command::SpeakStep],
        }
    }

    fn write_wav(&mut self, path: Option<String>) -> Vec<Command> {
        let Some(m) = self.speak.as_ref() else {
            self.error = Some("w writes the WAV of speak mode: press u first".into());
            return vec![];
        };
        match (&m.utterance, m.finished()) {
            (Some(u), true) => {
                let p = path.unwrap_or_else(|| default_wav_path(u));
                vec![Command::SpeakWav(p.into())]
            }
            _ => {
                self.error =
                    Some("nothing to write yet: say an utterance to its end (r) before w".into());
                vec![]
            }
        }
    }

    /// Take a speech frame from the worker: its activations drive the bars; the end stops a run.
    pub(super) fn on_speech(&mut self, f: SpeechFrame) {
        self.activations = f.activations;
        if f.finished() {
            self.running = false;
        }
        if let Some(m) = self.speak.as_mut() {
            m.frame = Some(f);
        }
    }

    /// Speak mode's part of the script's JSON state.
    pub(super) fn speak_report(&self) -> Option<SpeakState<'_>> {
        let m = self.speak.as_ref()?;
        let f = m.frame.as_ref();
        let segments = f.and_then(|f| f.report.as_ref()).map(|r| {
            r.segments
                .iter()
                .map(|s| SegmentState {
                    phoneme: &s.phoneme,
                    start_s: s.start_s,
                    end_s: s.end_s,
                    heard_as: s.vowel.as_ref().map(|v| v.heard_as.as_str()),
                    sealed: s.closure.as_ref().map(|c| c.sealed),
                })
                .collect()
        });
        Some(SpeakState {
            rate: m.rate,
            utterance: m.utterance.as_deref(),
            step: f.map(|f| f.step),
            steps: f.map(|f| f.steps),
            t_s: f.map(|f| f.t_s),
            duration_s: f.map(|f| f.duration_s),
            phoneme: f.and_then(|f| f.phoneme.as_ref().map(|p| p.0.as_str())),
            epg_contacts: f.map(|f| f.epg.count()),
            epg: f.map(|f| f.epg.palatogram().lines().map(str::to_string).collect()),
            area_sections: f.map(|f| f.area.len()),
            area_min_cm2: f.map(|f| f.area.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min)),
            finished: m.finished(),
            samples: f.map(|f| f.samples),
            wav: f.and_then(|f| f.wav.as_deref()),
            segments,
        })
    }
}

/// The speak mode's state in the dashboard's script-mode report.
#[derive(Debug, serde::Serialize)]
pub struct SpeakState<'a> {
    /// Speaking rate, syllables/s.
    pub rate: f64,
    /// The utterance typed, once given.
    pub utterance: Option<&'a str>,
    /// Step shown and steps in all.
    pub step: Option<usize>,
    /// See `step`.
    pub steps: Option<usize>,
    /// Time of the step shown and the utterance's length, s.
    pub t_s: Option<f64>,
    /// See `t_s`.
    pub duration_s: Option<f64>,
    /// The phoneme whose command is in force.
    pub phoneme: Option<&'a str>,
    /// Electrodes in contact, and the EPG frame as text rows.
    pub epg_contacts: Option<usize>,
    /// See `epg_contacts`.
    pub epg: Option<Vec<String>>,
    /// Sections of the area function and its smallest area, cm².
    pub area_sections: Option<usize>,
    /// See `area_sections`.
    pub area_min_cm2: Option<f64>,
    /// Whether the run has finished.
    pub finished: bool,
    /// Audio samples synthesised.
    pub samples: Option<usize>,
    /// The WAV written, if any.
    pub wav: Option<&'a str>,
    /// The utterance's acoustic segments, once run.
    pub segments: Option<Vec<SegmentState<'a>>>,
}

/// One acoustic segment in [`SpeakState`].
#[derive(Debug, serde::Serialize)]
pub struct SegmentState<'a> {
    /// The phoneme.
    pub phoneme: &'a str,
    /// Start and end, s.
    pub start_s: f64,
    /// See `start_s`.
    pub end_s: f64,
    /// The vowel it is heard as (vowels).
    pub heard_as: Option<&'a str>,
    /// Whether the closure sealed (stops and nasals).
    pub sealed: Option<bool>,
}
