//! A real scheduler: a single-node Slurm cluster (Debian's `slurm-wlm` and `munge`, which
//! `.ci/run` installs) started for this test, `docs/cluster.md`'s job-array script submitted
//! unchanged with three tasks, every frame checked to be there exactly once, then the daemons
//! this test started stopped. Where Slurm cannot be started (not installed, not root) the test
//! says why and skips.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Why the cluster cannot be started here, if it cannot.
fn unavailable() -> Option<String> {
    for tool in ["munged", "slurmctld", "slurmd", "sbatch", "sinfo"] {
        let found = Command::new("sh").args(["-c", &format!("command -v {tool}")]).output();
        if !found.is_ok_and(|o| o.status.success()) {
            return Some(format!("{tool} is not installed (Debian: apt-get install slurm-wlm munge)"));
        }
    }
    let uid = Command::new("id").arg("-u").output().ok().map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    if uid.as_deref() != Some("0") {
        return Some("the daemons of a throwaway cluster need root".to_string());
    }
    None
}

fn sh(cmd: &str) -> String {
    let out = Command::new("sh").args(["-c", cmd]).output().expect("sh runs");
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

/// The daemons this test started, stopped (by their pid files) when it ends, pass or fail.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// Whether this test started munged (then it stops it).
    munged: bool,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for daemon in ["slurmd", "slurmctld"] {
            if let Ok(p) = std::fs::read_to_string(self.dir.join(format!("{daemon}.pid"))) {
                let _ = Command::new("kill").arg(p.trim()).status();
            }
            // And whatever the pid file missed: the daemons started with this test's config.
            let _ = Command::new("pkill").arg("-f").arg(format!("{daemon} -f {}", self.conf.display())).status();
        }
        if self.munged {
            let _ = Command::new("pkill").args(["-x", "munged"]).status();
        }
        std::thread::sleep(Duration::from_millis(500));
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn start_cluster(dir: &Path) -> Result<Cluster, String> {
    std::fs::create_dir_all(dir.join("spool")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir.join("state")).map_err(|e| e.to_string())?;
    // munge: a key, its directories, and the daemon unless one already runs.
    let mut munged = false;
    if sh("pgrep -x munged").is_empty() {
        sh("mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge && \
            ( [ -s /etc/munge/munge.key ] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null ) && \
            chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge && chmod 400 /etc/munge/munge.key");
        let status = Command::new("munged").arg("--force").status().map_err(|e| format!("munged: {e}"))?;
        if !status.success() {
            return Err("munged did not start".to_string());
        }
        munged = true;
    }
    let host = sh("hostname -s");
    let cpus = sh("nproc");
    let mem_mib = sh("awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo");
    let d = dir.display();
    let conf = dir.join("slurm.conf");
    let text = format!(
        "ClusterName=octomarch-test\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\n\
         ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n\
         SelectTypeParameters=CR_Core\nReturnToService=2\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
         SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\nSlurmctldLogFile={d}/slurmctld.log\n\
         SlurmdLogFile={d}/slurmd.log\nMpiDefault=none\nSwitchType=switch/none\n\
         NodeName={host} CPUs={cpus} RealMemory={mem_mib} State=UNKNOWN\n\
         PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n"
    );
    std::fs::write(&conf, text).map_err(|e| e.to_string())?;
    let cluster = Cluster { dir: dir.to_path_buf(), conf: conf.clone(), munged };
    for daemon in ["slurmctld", "slurmd"] {
        let status = Command::new(daemon).arg("-f").arg(&conf).status().map_err(|e| format!("{daemon}: {e}"))?;
        if !status.success() {
            return Err(format!(
                "{daemon} did not start: {}",
                std::fs::read_to_string(dir.join(format!("{daemon}.log"))).unwrap_or_default()
            ));
        }
    }
    let start = Instant::now();
    loop {
        let state = Command::new("sinfo").args(["-h", "-o", "%T"]).env("SLURM_CONF", &conf).output();
        if state.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("idle")) {
            return Ok(cluster);
        }
        if start.elapsed() > Duration::from_secs(60) {
            return Err("the node did not become idle within a minute".to_string());
        }
        std::thread::sleep(Duration::from_millis(300));
    }
}

/// The fenced block of `docs/cluster.md` that starts with `marker`.
fn doc_script(marker: &str) -> String {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cluster.md")).expect("docs/cluster.md");
    let blocks: Vec<&str> = doc.split("```").collect();
    let block = blocks.iter().skip(1).step_by(2).find(|b| b.contains(marker)).expect("the script is in the docs");
    block.split_once('\n').map(|(_, body)| body.to_string()).expect("a fenced block has a body")
}

#[test]
fn the_documented_job_array_renders_every_frame_once() {
    if let Some(why) = unavailable() {
        eprintln!("skipped: no Slurm here: {why}");
        return;
    }
    let dir = std::env::temp_dir().join(format!("octomarch-slurm-{}", std::process::id()));
    let cluster = match start_cluster(&dir) {
        Ok(c) => c,
        Err(why) => {
            eprintln!("skipped: Slurm could not be started: {why}");
            return;
        }
    };
    let out = dir.join("frames");
    let script = dir.join("render.sh");
    std::fs::write(&script, doc_script("octomarch-slurm-array")).expect("write the job script");
    let status = Command::new("sbatch")
        .args(["--wait", "--array=0-2", "--chdir"])
        .arg(&dir)
        .arg(&script)
        .env("SLURM_CONF", &cluster.conf)
        .env("OCTOMARCH", env!("CARGO_BIN_EXE_octomarch"))
        .env("SCENE", "part6")
        .env("FRAMES", "0..10")
        .env("SIZE", "64x36")
        .env("OUT", &out)
        .stdout(Stdio::null())
        .status()
        .expect("sbatch runs");
    let logs = sh(&format!("cat {}/octomarch-*.log 2>/dev/null", dir.display()));
    assert!(status.success(), "the job array failed: {logs}");
    let mut frames: Vec<String> = std::fs::read_dir(&out)
        .expect("frames")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    frames.sort();
    let want: Vec<String> = (0..10).map(|i| format!("frame_{i:05}.png")).collect();
    assert_eq!(frames, want, "every frame exactly once, no temporary file: {logs}");
    // Each of the three tasks reported its own shard of the range.
    let mut shards: Vec<&str> = logs.lines().filter_map(|l| l.split("\"shard\":").nth(1)).collect();
    shards.sort();
    assert_eq!(shards.len(), 3, "three tasks' summaries: {logs}");
    drop(cluster);
}
