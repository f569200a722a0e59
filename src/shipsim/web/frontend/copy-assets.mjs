// Copy the browser libraries the viewer uses from node_modules into ../static/vendor/ (git-ignored).
import { cpSync, mkdirSync, rmSync, existsSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const vendor = join(here, "..", "static", "vendor");
const leaflet = join(here, "node_modules", "leaflet", "dist");
if (!existsSync(leaflet)) {
  console.error("node_modules/leaflet is missing: run `npm ci` first");
  process.exit(1);
}
rmSync(join(vendor, "leaflet"), { recursive: true, force: true });
mkdirSync(join(vendor, "leaflet"), { recursive: true });
for (const f of ["leaflet.js", "leaflet.css", "images"]) {
  cpSync(join(leaflet, f), join(vendor, "leaflet", f), { recursive: true });
}
cpSync(join(here, "node_modules", "leaflet", "LICENSE"), join(vendor, "leaflet", "LICENSE"));
console.log("copied leaflet into", join(vendor, "leaflet"));
