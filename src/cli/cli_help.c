/*
 * cli_help.c - the commands of the command line: name, arguments, summary
 * and the prose of their help around the options, which cli_options.c
 * makes from the option table (see cli_options.h).
 */
#include "cli/cli_options.h"

static const char run_intro[] =
    "Simulates SCENARIO (an INI file, e.g. scenarios/paper.ini) once, with the draw of\n"
    "the scenario's seed, under one case; for a controlled case it also runs case none\n"
    "on the same draw (no output) for the delay ratio, and for every case the same\n"
    "draw with its waves removed (case none, no output) for the removable ratio.\n"
    "The options that set a scenario key are applied to the scenario in command-line\n"
    "order and checked like the file.\n"
    "\n";

static const char run_outro[] =
    "files in DIR:\n"
    "  density.csv   t_s,cell,rho_veh_per_km: true density of every cell at every step\n"
    "                (t_s time s, cell 0-based from upstream, density veh/km both lanes)\n"
    "  estimate.csv  t_s,cell,rho_hat: the observer's reconstruction, veh/km\n"
    "  cavs.csv      t_s,id,type,y_km,v_kmh,u_kmh,sensing: every CAV on the road; id its\n"
    "                index in the draw, type inactive|probe|actuator, y_km position,\n"
    "                v_kmh speed, u_kmh commanded speed (>= V: not controlled),\n"
    "                sensing 1 if it reported this step\n"
    "  waves.csv     t_s,wave,tail_cell,head_cell,head_km,rho_c,source: stop-and-go waves;\n"
    "                source plant (truth) or tracker (estimate); head_km the head z,\n"
    "                rho_c jam density veh/km\n"
    "  params.ini    every resolved parameter and the seed: 'cavsim run DIR/params.ini'\n"
    "                redoes the run exactly; an option that starts a program, opens a\n"
    "                connection or names a path is not taken from a file (README,\n"
    "                Trust): it prints the command line to type instead (exit 2)\n"
    "  summary.csv   one row: scenario,plant,case,seed,G_km,p_p,p_a,overrides (key=value;..\n"
    "                as applied), tts_veh_h (total time spent, segment + queue, veh h),\n"
    "                tts_min_veh_h (q0/V*l*t_sim), tts_unc_veh_h (TTS of case none, same\n"
    "                draw), delay_ratio ((tts-tts_min)/(tts_unc-tts_min); 1 for none),\n"
    "                tts_free_veh_h (TTS of case none on the same draw without its waves:\n"
    "                same inflow, humans and CAVs), removable_ratio ((tts-tts_free)/\n"
    "                (tts_unc-tts_free): the share of the waves' cost left; 1 for none;\n"
    "                empty when tts_unc-tts_free < 1 veh h, nothing to remove),\n"
    "                messages (sensing reports: sensing CAVs x steps; full: cells x steps),\n"
    "                rmse (of rho_hat against rho, veh/km), veh_in, veh_out (vehicles\n"
    "                that entered / left the segment), queue_end_veh (upstream queue at\n"
    "                the end), fuel_kg, co2_kg (fuel burnt and CO2 emitted on the\n"
    "                segment, SUMO's emission model; empty on the CTM), fuel_ratio,\n"
    "                co2_ratio (against case none, same draw), wall_s (wall-clock\n"
    "                time of the run)\n"
    "A run into DIR works in DIR.tmp.XXXXXX beside it when DIR holds an earlier run;\n"
    "SIGINT or SIGTERM stops it (exit 128+N) with the temporary removed, and one a\n"
    "killed run left is removed by the next run into DIR.\n"
    "\n"
    "stdout: one line with TTS, delay ratio, removable ratio and messages.\n";

static const char sweep_intro[] =
    "Runs the scenario's [sweep] grid: every G (sweep.gap_km) x p_p (sweep.p_probe) x\n"
    "p_a (sweep.p_actuator) x run r = 0..R-1 is a job with one traffic draw, seed\n"
    "draw_run_seed(seed, r) (the same traffic for run r in every combination and case),\n"
    "on which every listed case runs (none first), and once more case none on the draw\n"
    "without its waves (no row of its own: its TTS is every row's tts_free_veh_h).\n"
    "\n";

static const char sweep_outro[] =
    "Rows are appended one whole job at a time as jobs finish, so an interrupted sweep\n"
    "loses nothing; running the same command again resumes, adding only missing rows.\n"
    "Resuming into a file from another scenario, seed, plant, grid or shard, or a file\n"
    "without its FILE.meta, is refused (exit 2).  More --runs may be added on resume.\n"
    "Progress (done/total jobs, rate, ETA) goes to stderr: one updating line on a\n"
    "terminal; in a log a line only after jobs finished, at most every 30 s or\n"
    "10 % of the jobs.  The rate is jobs/s, or s/job below one job a second.\n"
    "\n"
    "columns: plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,\n"
    "         tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,\n"
    "         queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s\n"
    "  run the draw's number, seed its seed; the rest as in 'cavsim run --help'\n"
    "  (delay_ratio and removable_ratio against the none run of the same job;\n"
    "  removable_ratio empty when the waves cost under 1 veh h).\n"
    "A sweep file of an older format (without tts_free_veh_h, removable_ratio) is\n"
    "not resumed or merged (exit 2); 'cavsim summarize' still reads it.\n";

static const char summarize_intro[] =
    "Groups the rows of a sweep file by (plant, G, p_p, p_a, case) and prints the median\n"
    "delay ratio (empty ratios ignored), the reduction of the delay 100*(1 - median) in\n"
    "%, the median removable ratio (empty ratios ignored: rows whose waves cost under\n"
    "1 veh h) and the median messages per run, as a table with a line per G x p_p and\n"
    "a column per case.  Beside the G = 0.5 km lines (p_a = 0.3) it shows the paper's\n"
    "headline reductions: full ~80 %, all ~72 %; predefined ~60 % and adaptive ~65 %\n"
    "at the paper's lowest p_p (0.1).  A file without removable_ratio (an older sweep)\n"
    "is still summarized: its removable medians are empty (--csv), or a note stands\n"
    "in place of their table.  The delay ratio is empty where case none's delay is\n"
    "under 1 veh h.\n"
    "\n"
    "The tail: each row is paired with case none's row of the same draw (same G, p_p,\n"
    "p_a, channel point and run).  Per group, over the draws that have one: the share\n"
    "worse than none by more than 0.01 veh h, the total excess TTS of those, and the\n"
    "worst draw (run, seed, TTS - TTS_none: negative when control never hurts).\n"
    "\n"
    "Every median has a 95 % bootstrap percentile interval: 2000 resamples of the\n"
    "group's draws with replacement, the 2.5 % and 97.5 % points of their medians,\n"
    "GSL's mt19937 seeded with 20240520 for each interval (so the same file always\n"
    "gives the same intervals); the table shows them in blocks of their own and says\n"
    "the method on its last line.\n"
    "\n"
    "--against X pairs every other case C with X on the common draws (as the tail\n"
    "pairs with none) and prints, instead of the medians, the median of C - X of the\n"
    "delay ratio, the removable ratio and TTS with their intervals, the share of\n"
    "draws where X is beaten (C's TTS below X's by more than 0.01 veh h) and the\n"
    "two-sided Wilcoxon signed-rank p-value of the TTS differences, as R's\n"
    "wilcox.test: zeros dropped, mid-ranks for ties, exact for n <= 25 without ties\n"
    "or zeros, else the normal approximation with tie and continuity correction\n"
    "(the method is printed with each p).\n"
    "\n"
    "A sweep with rows of controller oracle (the hindsight bound) ends with each other\n"
    "controller's share of the achievable per case: (TTS_none - TTS_C) / (TTS_none -\n"
    "TTS_oracle) of each draw, over the draws where the oracle removes at least 1 veh h,\n"
    "its median and interval; 'no oracle row of this case' where the oracle did not run.\n"
    "\n";

static const char summarize_outro[] =
    "A malformed file is reported as file:line: column: reason, exit 2.\n";

static const char merge_intro[] =
    "Joins sweep files of one sweep (e.g. the slices of --shard K/M) into OUT.csv, which\n"
    "must not exist, and writes OUT.csv.meta.  Every input's sidecar must agree on the\n"
    "scenario fingerprint, seed, plant and grid; a row key (G, p_p, p_a, run, case) in\n"
    "two inputs is refused (exit 2).  'cavsim sweep ... --fill-in --out OUT.csv' then\n"
    "fills any jobs the inputs lacked (and refuses if OUT.csv does not exist).  By hand:\n"
    "the header of one file and 'tail -n +2' of each.\n"
    "\n";

static const char compare_intro[] =
    "Runs one draw (the scenario's seed) on both plants, the CTM and SUMO, under\n"
    "case none and case C (default: all five cases), and writes\n"
    "  DIR/ctm/<case>/, DIR/sumo/<case>/  run directories as 'cavsim run' writes them\n"
    "                                     (both density fields, estimates, CAVs, ...)\n"
    "  DIR/compare.csv  plant,case,seed,tts_veh_h,tts_min_veh_h,delay_ratio,\n"
    "                   tts_free_veh_h,removable_ratio,messages,rmse,fuel_kg,co2_kg,\n"
    "                   fuel_ratio,co2_ratio: one row per\n"
    "                   plant and case (delay and removable ratio against case none\n"
    "                   of the same plant; tts_free the plant's TTS of the draw\n"
    "                   without waves, run once per plant; rmse of the reconstruction)\n"
    "DIR is new or empty, or an earlier compare's, replaced whole at the end (as for\n"
    "'cavsim run', also on SIGINT or SIGTERM).\n"
    "\n";

static const char calibrate_intro[] =
    "Measures SUMO's macroscopic traffic on the network (free-flow speed and capacity,\n"
    "queue discharge after a jam, jam density, wave speeds, the flow passing an\n"
    "actuator held at 10, 20, 30, 50 and 70 km/h in either lane, and a wave of the\n"
    "SUMO plant) and writes one row per quantity beside the CTM value of SCENARIO\n"
    "(default scenarios/paper.ini):\n"
    "  FILE.csv  quantity,value,unit,ctm,comment\n"
    "It prints the passing-flow table as scenario lines (pass_u_kmh, pass_vehh) for\n"
    "each lane (actuator_lane).  It takes about a minute.  On a scenario with a\n"
    "[corridor] it measures the corridor's first on-ramp merge (capacity, discharge\n"
    "with both approaches queued, the main line's share) and its first lane drop\n"
    "(free capacity, discharge from its queue) on the corridor's own network instead,\n"
    "and prints merge_priority and alpha lines (--sumo-net refused).  docs/SUMO.md\n"
    "discusses the figures.\n"
    "\n";

static const char forecast_intro[] =
    "How far the observer's CTM sees: for --runs draws (seeds as a sweep's) and\n"
    "the cases none, adaptive, full (or --case C), one run each with, every 300 s,\n"
    "the CTM run ahead from the estimate (tracked waves, commanded actuators held)\n"
    "by 1, 5, 10, 20 min and compared with the plant: a row per lead, plant,run,\n"
    "seed,case,lead_min,origins,rmse_vehkm,tts_pred_veh_h,tts_plant_veh_h,\n"
    "tts_abs_err_veh_h.  FILE must not exist.\n"
    "\n";

const struct cli_command_doc cli_commands[CLI_COMMAND_COUNT] = {
    [CLI_RUN] = {"run", "SCENARIO --out DIR", "one run of one case, every per-step table",
                 run_intro, run_outro},
    [CLI_SWEEP] = {"sweep", "SCENARIO --out FILE", "the [sweep] grid x runs x cases, resumable",
                   sweep_intro, sweep_outro},
    [CLI_SUMMARIZE] = {"summarize", "FILE", "median delay and removable ratios of a sweep file",
                       summarize_intro, summarize_outro},
    [CLI_MERGE] = {"merge", "OUT IN1 IN2 ...", "join the --shard files of one sweep", merge_intro,
                   ""},
    [CLI_COMPARE] = {"compare", "SCENARIO --out DIR", "one draw on the CTM and on SUMO, every case",
                     compare_intro, ""},
    [CLI_CALIBRATE] = {"calibrate", "[SCENARIO] --out FILE",
                       "measure SUMO's traffic against the CTM", calibrate_intro, ""},
    [CLI_RING] = {"ring", "--out DIR", "the ring of Stern et al. on SUMO, with or without control",
                  "", ""},
    [CLI_FORECAST] = {"forecast", "SCENARIO --out FILE",
                      "the observer's CTM run ahead 1-20 min against the plant", forecast_intro,
                      ""},
};
