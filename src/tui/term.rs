//! The interactive loop: redraw at a fixed rate, read keys without blocking, drain worker
//! replies with `try_recv`, so a long solve never freezes the screen. The terminal is restored
//! on quit, on error and on panic.
use super::app::{Action, App};
use super::keys;
use super::view;
use super::worker::Worker;
use crate::error::{GlossaError, Result};
use crossterm::event::{self, Event};
use std::time::{Duration, Instant};

/// Target frame period: 40 fps.
pub const FRAME: Duration = Duration::from_millis(25);

/// Run the interactive dashboard in the terminal until the user quits.
pub fn run(level: u32, opts: &super::Options) -> Result<()> {
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        ratatui::restore();
        prev(info);
    }));
    let mut terminal = ratatui::try_init().map_err(|e| GlossaError::io("terminal", e))?;
    let r = event_loop(&mut terminal, level, opts);
    ratatui::restore();
    r
}

fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    level: u32,
    opts: &super::Options,
) -> Result<()> {
    let worker = Worker::spawn_opts(level, opts);
    let mut app = App::new();
    app.level = level;
    let mut startup = opts.startup_actions()?;
    let mut frames = 0u32;
    let mut fps_t0 = Instant::now();
    let mut next = Instant::now();
    while !app.quit {
        while let Ok(r) = worker.rx.try_recv() {
            app.on_reply(r);
        }
        if app.ready() && !startup.is_empty() {
            for a in std::mem::take(&mut startup) {
                for c in app.apply(a) {
                    worker.send(c);
                }
            }
        }
        if app.running && app.ready() && app.in_flight == 0 {
            for c in app.apply(Action::Step) {
                worker.send(c);
            }
        }
        let t = Instant::now();
        terminal
            .draw(|f| view::draw(f, &app))
            .map_err(|e| GlossaError::io("terminal", e))?;
        app.frame_ms = t.elapsed().as_secs_f64() * 1e3;
        frames += 1;
        let el = fps_t0.elapsed().as_secs_f64();
        if el >= 1.0 {
            app.fps = frames as f64 / el;
            frames = 0;
            fps_t0 = Instant::now();
        }
        next += FRAME;
        let now = Instant::now();
        if next < now {
            next = now;
        }
        // Handle keys until the next frame is due.
        loop {
            let wait = next.saturating_duration_since(Instant::now());
            if !event::poll(wait).map_err(|e| GlossaError::io("terminal", e))? {
                break;
            }
            if let Event::Key(k) = event::read().map_err(|e| GlossaError::io("terminal", e))? {
                let a = match app.prompt.as_mut() {
                    Some(buf) => keys::prompt_key(buf, &k),
                    None => keys::action(&k),
                };
                if let Some(a) = a {
                    // Actions that need the engine wait until it is ready.
                    let ui_only = matches!(
                        a,
                        Action::Quit
                            | Action::ToggleHelp
                            | Action::OpenPrompt
                            | Action::OpenFormantPrompt
                            | Action::OpenUtterancePrompt
                            | Action::ClosePrompt
                            | Action::TogglePlane
                    );
                    if app.ready() || ui_only {
                        for c in app.apply(a) {
                            worker.send(c);
                        }
                    }
                }
            }
            if app.quit {
                break;
            }
        }
    }
    Ok(())
}
