// Copy the browser libraries the viewer and the API docs use from node_modules into ../static/vendor/ (git-ignored).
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

// Swagger UI for the OpenAPI pages at /docs (FastAPI would otherwise load it from a CDN)
const swagger = join(here, "node_modules", "swagger-ui-dist");
rmSync(join(vendor, "swagger-ui"), { recursive: true, force: true });
mkdirSync(join(vendor, "swagger-ui"), { recursive: true });
for (const f of ["swagger-ui-bundle.js", "swagger-ui.css", "LICENSE", "NOTICE"]) {
  cpSync(join(swagger, f), join(vendor, "swagger-ui", f));
}
console.log("copied leaflet and swagger-ui into", vendor);
