// End-to-end check of the browser panel in real headless Chromium, driven by Playwright
// (playwright-core, installed by studio/tests/panel_browser.rs). Run by that test:
//   node tools/panel/e2e.cjs URL TASK_FILE OUT_DIR
// env PLAYWRIGHT_DIR: the directory whose node_modules holds playwright-core.
// Steps: the page shows the first plan's mode timeline; moving the `goal_x` slider replans and
// the timeline changes; the scrubber moves the cursor; Replan plans again; Save writes the
// value into the task file. Screenshots go to OUT_DIR.
// Prints one `e2e: ...` line per step; exits non-zero with the reason on any failure.
"use strict";
const path = require("path");
const fs = require("fs");
const os = require("os");
const { chromium } = require(path.join(process.env.PLAYWRIGHT_DIR, "node_modules", "playwright-core"));

const [url, taskFile, outDir] = process.argv.slice(2);
const PLAN_MS = 300000;

async function timeline(page) {
  return page.$eval("#timeline", (svg) => ({
    run: svg.getAttribute("data-run"),
    modes: [...svg.querySelectorAll("rect")].map((r) =>
      [r.dataset.ee, r.dataset.contact, r.dataset.t0, r.dataset.t1].join(":")).join(" "),
    info: document.getElementById("plan-info").textContent,
  }));
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "locoman-panel-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
    viewport: { width: 1280, height: 900 },
  });
  try {
    const page = context.pages()[0] || await context.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForSelector("#timeline rect", { timeout: PLAN_MS });
    const first = await timeline(page);
    console.log(`e2e: first plan #${first.run}: ${first.info}`);
    if (!/^#\d+: solved/.test(first.info)) throw new Error("the first plan is not shown as solved: " + first.info);
    await page.screenshot({ path: path.join(outDir, "panel-first-plan.png"), fullPage: true });

    const slider = page.locator('input[type=range][data-name="goal_x"]');
    await slider.waitFor({ timeout: 10000 });
    await slider.fill("2");
    await page.waitForFunction((run) => {
      const svg = document.getElementById("timeline");
      return svg.getAttribute("data-run") !== run && svg.querySelector("rect");
    }, first.run, { timeout: PLAN_MS });
    const second = await timeline(page);
    console.log(`e2e: after the slider, plan #${second.run}: ${second.info}`);
    if (second.modes === first.modes) throw new Error("the mode timeline did not change:\n" + second.modes);
    if (!/base ends at \(1\.[89]|base ends at \(2\.[01]/.test(second.info)) throw new Error("the new plan does not end near x = 2: " + second.info);
    await page.screenshot({ path: path.join(outDir, "panel-after-slider.png"), fullPage: true });

    // The time scrubber moves the cursor over the timeline.
    await page.locator("#scrubber").fill("1");
    await page.waitForFunction(() => Number(document.getElementById("time").textContent) > 0.5, null, { timeout: 10000 });
    const cursor = await page.$eval("#cursor-modes", (l) => Number(l.getAttribute("x1")));
    if (!(cursor > 120)) throw new Error("the cursor did not move: x1 = " + cursor);
    console.log(`e2e: scrubbed to t = ${await page.textContent("#time")} s`);

    // Replan plans again although nothing changed.
    await page.click("#replan");
    await page.waitForFunction((run) => document.getElementById("timeline").getAttribute("data-run") === String(Number(run) + 1), second.run, { timeout: PLAN_MS });
    console.log(`e2e: replan gave plan #${(await timeline(page)).run}`);

    await page.click('button[data-save="goal_x"]');
    await page.waitForFunction(() => [...document.querySelectorAll("#notices li")].some((l) => l.textContent.startsWith("saved `goal_x`")), null, { timeout: 20000 });
    const text = fs.readFileSync(taskFile, "utf8");
    if (!text.includes("let goal_x = tunable(2 m, 0.4 m..2.4 m) // the goal, tuned in the panel")) throw new Error("the file does not hold the saved value:\n" + text);
    console.log("e2e: saved goal_x = 2 into the task file");
    await page.screenshot({ path: path.join(outDir, "panel-saved.png"), fullPage: true });
    if (errors.length) throw new Error("page errors: " + errors.join("; "));
    console.log("e2e: ok");
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
})().catch((e) => { console.error("e2e: FAILED: " + (e && e.stack || e)); process.exit(1); });
