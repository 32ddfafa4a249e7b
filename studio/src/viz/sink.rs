//! Where recordings go: a spawned native viewer, a running viewer's URL, an `.rrd` file, or
//! Rerun's web viewer served from this process. Each [`Viewer::recording`] is a new recording
//! (its own recording id, same application id), so replans stay apart in the viewer.
//!
//! - `spawn`: starts the `rerun` binary from `PATH` (`pip install rerun-sdk==0.36.3` puts it
//!   there) unless one already listens on the default port, then connects over gRPC;
//! - `connect URL`: a `rerun+http://HOST:PORT/proxy` URL of a running viewer or server;
//! - `save FILE`: every recording into one `.rrd`, rewritten atomically after each update, so
//!   the file is always complete and readable;
//! - `web`: a gRPC server and the web viewer's HTTP server in this process, for a browser.

use rerun::sink::MemorySinkStorage;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::PathBuf;

use super::APP_ID;
use super::blueprint::default_blueprint;

/// Where recordings go.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    Spawn,
    Connect(String),
    Save(PathBuf),
    Web { web_port: u16, grpc_port: u16 },
}

impl Target {
    /// Parses the words after `--rerun`: `spawn`, `connect URL`, `save FILE`, `web`.
    pub fn parse(words: &[String], web_port: u16, grpc_port: u16) -> Result<Target, String> {
        let usage = "expected `--rerun spawn`, `--rerun connect URL`, `--rerun save FILE.rrd` or `--rerun web`";
        match words {
            [w] if w == "spawn" => Ok(Target::Spawn),
            [w] if w == "web" => Ok(Target::Web {
                web_port,
                grpc_port,
            }),
            [w, url] if w == "connect" => Ok(Target::Connect(url.clone())),
            [w, file] if w == "save" => Ok(Target::Save(PathBuf::from(file))),
            _ => Err(format!("{usage}, got `{}`", words.join(" "))),
        }
    }
}

/// What the web target keeps alive: the gRPC server (it lives as long as its stream) and the
/// HTTP server of the viewer.
struct WebServer {
    _grpc: RecordingStream,
    /// `re_web_viewer_server::WebViewerServer`, which `rerun` does not re-export.
    _http: Box<dyn std::any::Any>,
    url: String,
}

/// A recording destination; see the module docs.
pub struct Viewer {
    target: Target,
    web: Option<WebServer>,
    saved: Vec<(RecordingStream, MemorySinkStorage)>,
    /// Replace an existing `.rrd` (the first write only; later ones replace our own file).
    force: bool,
    written: bool,
}

impl Viewer {
    /// Opens the target (starts the web servers for `web`). `force`: an existing `save` file may
    /// be replaced.
    pub fn open(target: Target, force: bool) -> Result<Viewer, String> {
        if let Target::Save(file) = &target
            && file.exists()
            && !force
        {
            return Err(format!(
                "`{}` exists (use --force to replace it)",
                file.display()
            ));
        }
        let web = match &target {
            Target::Web {
                web_port,
                grpc_port,
            } => Some(serve_web(*web_port, *grpc_port)?),
            _ => None,
        };
        Ok(Viewer {
            target,
            web,
            saved: Vec::new(),
            force,
            written: false,
        })
    }

    /// The browser URL of the web viewer (`web` target only).
    pub fn web_url(&self) -> Option<&str> {
        self.web.as_ref().map(|w| w.url.as_str())
    }

    /// A new recording named `name`, with the default blueprint.
    pub fn recording(&mut self, name: &str) -> Result<RecordingStream, String> {
        let builder = RecordingStreamBuilder::new(APP_ID)
            .recording_name(name)
            .with_blueprint(default_blueprint());
        let rec = match &self.target {
            Target::Spawn => builder.spawn(),
            Target::Connect(url) => builder.connect_grpc_opts(url.clone()),
            Target::Web { grpc_port, .. } => {
                builder.connect_grpc_opts(format!("rerun+http://127.0.0.1:{grpc_port}/proxy"))
            }
            Target::Save(_) => {
                let (rec, storage) = builder.memory().map_err(|e| e.to_string())?;
                self.saved.push((rec.clone(), storage));
                Ok(rec)
            }
        }
        .map_err(|e| format!("cannot open a Rerun recording: {e}"))?;
        Ok(rec)
    }

    /// Makes everything logged so far visible: flushes the streams, and for `save` rewrites
    /// the `.rrd` with every recording (atomically).
    pub fn flush(&mut self) -> Result<(), String> {
        let Target::Save(file) = &self.target else {
            return Ok(());
        };
        let storages: Vec<&MemorySinkStorage> = self.saved.iter().map(|(_, s)| s).collect();
        let bytes = MemorySinkStorage::concat_memory_sinks_as_bytes(&storages)
            .map_err(|e| format!("cannot encode the recording: {e}"))?;
        let replace = self.force || self.written;
        crate::commands::compile::write_atomic(file, &bytes, replace)
            .map_err(|e| format!("cannot write `{}`: {e}", file.display()))?;
        self.written = true;
        Ok(())
    }
}

fn serve_web(web_port: u16, grpc_port: u16) -> Result<WebServer, String> {
    let grpc = RecordingStreamBuilder::new(APP_ID)
        .recording_name("server")
        .serve_grpc_opts("127.0.0.1", grpc_port, rerun::ServerOptions::default())
        .map_err(|e| format!("cannot serve gRPC on port {grpc_port}: {e}"))?;
    let proxy = format!("rerun+http://127.0.0.1:{grpc_port}/proxy");
    let http = rerun::serve_web_viewer(rerun::web_viewer::WebViewerConfig {
        bind_ip: "127.0.0.1".into(),
        web_port: web_port.into(),
        connect_to: vec![proxy.clone()],
        open_browser: false,
        ..Default::default()
    })
    .map_err(|e| format!("cannot serve the web viewer on port {web_port}: {e}"))?;
    let url = format!(
        "http://127.0.0.1:{web_port}/?url={}&renderer=webgl",
        proxy.replace('+', "%2B")
    );
    Ok(WebServer {
        _grpc: grpc,
        _http: Box::new(http),
        url,
    })
}
