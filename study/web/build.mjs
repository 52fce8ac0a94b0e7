// Bundles the experiment (src/main.js with jsPsych and its plugins from node_modules) into
// dist/experiment.js and copies jsPsych's stylesheet: the page then needs no network.
//   node build.mjs            (npm run build)
import { build } from "esbuild";
import { copyFileSync, mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
mkdirSync(join(here, "dist"), { recursive: true });
await build({
  entryPoints: [join(here, "src", "main.js")],
  bundle: true,
  format: "iife",
  target: ["chrome100", "firefox100", "safari15"],
  outfile: join(here, "dist", "experiment.js"),
  sourcemap: true,
  logLevel: "warning",
});
copyFileSync(join(here, "node_modules", "jspsych", "css", "jspsych.css"), join(here, "dist", "jspsych.css"));
console.log("study/web: built dist/experiment.js and dist/jspsych.css");
