// An example jsPsych timeline of the paper's procedure (S1.1) with the virtual-tools plugin:
// consent, instructions, a playground level with no goal (a minimum time and 2 placements), two
// practice levels that must be solved (unsolved within their limit: the study ends, screened
// out), then the main levels -- every unpaired level plus one of each A/B pair, at random, in a
// random order, 2 minutes each with the option to move on after that and right after success --
// then a debrief. The levels and the design come from the experiment server (/api/design,
// /api/levels/NAME), so `vtools serve --experiment CONFIG` sets them.
//
// URL parameters (for piloting): speed=N (physics N times faster), post=URL (POST every
// placement there as it happens).
'use strict';

const params = new URLSearchParams(location.search);
const STORE = 'vt-jspsych-records';

async function getJSON(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return r.json();
}

// Each record also goes to localStorage as it happens: a crash or a closed tab loses nothing
// (a lab would send it to its own server with post_url, or JATOS's result data).
function keep(rec) {
  const all = JSON.parse(localStorage.getItem(STORE) || '[]');
  all.push(rec);
  localStorage.setItem(STORE, JSON.stringify(all));
}

async function main() {
  const design = await getJSON('/api/design');
  const names = [design.playground.level, ...design.practice.levels, ...design.main];
  const levels = {};
  await Promise.all(names.map(async (n) => (levels[n] = await getJSON(`/api/levels/${encodeURIComponent(n)}`))));

  const jsPsych = initJsPsych({
    on_finish: () => {
      window.vtExample.done = true;
      window.vtExample.data = jsPsych.data.get().values();
    },
  });
  window.vtExample = { done: false, jsPsych };

  // The paper's design: unpaired levels, and one of each A/B pair, in a random order.
  const chosen = [];
  const seen = new Set();
  for (const n of design.main) {
    const pair = design.pairs[n];
    if (!pair || !levels[pair]) chosen.push(n);
    else if (!seen.has(n)) {
      seen.add(n);
      seen.add(pair);
      chosen.push(jsPsych.randomization.sampleWithoutReplacement([n, pair].sort(), 1)[0]);
    }
  }
  const order = design.design === 'fixed' ? design.main : jsPsych.randomization.shuffle(design.design === 'all' ? design.main : chosen);

  const level = (name, stage, extra) => ({
    type: jsPsychVirtualTools,
    level: levels[name],
    level_name: name,
    speed: Number(params.get('speed') || 1),
    post_url: params.get('post'),
    on_event: keep,
    data: { stage },
    ...extra,
  });
  const page = (html, button) => ({ type: jsPsychHtmlButtonResponse, stimulus: html, choices: [button] });
  const t = design.texts;

  const timeline = [
    {
      type: jsPsychHtmlButtonResponse,
      stimulus: `<h2>Consent</h2><p>${t.consent}</p>`,
      choices: ['I agree', 'I do not agree'],
      data: { stage: 'consent', consent_version: t.consent_version },
      on_finish: (d) => {
        if (d.response !== 0) jsPsych.abortExperiment('<p>You did not consent; the study ends here.</p>');
      },
    },
    page(`<h2>Instructions</h2><p>${t.instructions}</p>`, 'Start'),
    level(design.playground.level, 'playground', {
      prompt: 'Playground: there is no goal. Try the tools.',
      time_limit_s: null,
      min_time_s: design.playground.min_seconds,
      min_placements: design.playground.min_placements,
    }),
    ...design.practice.levels.map((n) =>
      level(n, 'practice', {
        prompt: `Practice: ${levels[n].sucText || 'Get the red object into the green area.'}`,
        time_limit_s: design.practice.time_limit_s,
        on_finish: (d) => {
          if (!d.solved) jsPsych.abortExperiment('<p>The practice level was not solved; the study ends here.</p>');
        },
      }),
    ),
    ...order.map((n) => level(n, 'main', { time_limit_s: design.time_limit_s })),
    page(`<h2>Thank you</h2><p>${t.debrief}</p>`, 'Finish'),
  ];
  jsPsych.run(timeline);
}

main().catch((e) => {
  document.body.textContent = `Could not start the experiment: ${e.message}`;
  window.vtExample = { done: false, error: String(e) };
});
