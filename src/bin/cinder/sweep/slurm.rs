//! `--emit slurm`: the sweep as a Slurm job array. Task i runs `cinder sweep --task i DIR`, the
//! i-th run of [`SweepSpec::runs`], the same list the local pool works through, so the two
//! paths cannot drift apart (the pattern of CleanRL's `benchmark.py`).

use std::path::Path;

use super::spec::SweepSpec;

/// The folder under the sweep where each task's Slurm output goes.
pub const OUTPUT_DIR: &str = "slurm";

/// The batch script for `spec` in the sweep folder `out` (absolute), with `exe` the cinder
/// binary, at most `at_once` tasks running together, `cpus` per task and a `time` limit.
pub fn sbatch_script(
    spec: &SweepSpec,
    out: &Path,
    exe: &Path,
    at_once: usize,
    cpus: usize,
    time: &str,
) -> String {
    let n = spec.runs().len();
    let name = out.file_name().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let quote = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', r"'\''"));
    format!(
        "#!/bin/bash\n\
         # Written by `cinder sweep --emit slurm`: {n} runs of {base}, one array task each.\n\
         # Submit with `sbatch {script}`; follow with `cinder sweep --status {dir}`.\n\
         # A task whose run is done exits at once, an interrupted one resumes from last/, so\n\
         # submitting again continues the sweep. Edit --time to the longest run you expect.\n\
         #SBATCH --job-name=cinder-{name}\n\
         #SBATCH --array=0-{last}%{at_once}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={output}/task_%a.out\n\
         set -euo pipefail\n\
         exec {exe} sweep --task \"$SLURM_ARRAY_TASK_ID\" {dir}\n",
        base = spec.base_config.display(),
        script = out.join("sweep.sbatch").display(),
        dir = quote(out),
        last = n - 1,
        at_once = at_once.clamp(1, n),
        output = out.join(OUTPUT_DIR).display(),
        exe = quote(exe),
    )
}
