// The preset browser: list the presets, show the selected one's render. The URL names it.
const list = document.getElementById("presets");
const frame = document.getElementById("frame");
const caption = document.getElementById("caption");

function select(preset, button) {
  for (const b of list.querySelectorAll(".preset")) b.setAttribute("aria-current", "false");
  button.setAttribute("aria-current", "true");
  frame.src = preset.image;
  caption.textContent = `${preset.name}: ${preset.description}`;
  history.replaceState(null, "", `#${encodeURIComponent(preset.name)}`);
}

async function main() {
  const reply = await fetch("/api/presets");
  const { presets } = await reply.json();
  const wanted = decodeURIComponent(location.hash.slice(1)) || "cel-two-tone-teapot";
  let first = null;
  for (const preset of presets) {
    const button = document.createElement("button");
    button.className = "preset";
    button.dataset.name = preset.name;
    const thumb = document.createElement("img");
    thumb.src = preset.image;
    thumb.alt = "";
    thumb.loading = "lazy";
    const text = document.createElement("span");
    text.textContent = preset.name;
    const tech = document.createElement("small");
    tech.textContent = `${preset.technique} · ${preset.mesh}`;
    text.append(tech);
    button.append(thumb, text);
    button.addEventListener("click", () => select(preset, button));
    list.append(button);
    if (preset.name === wanted || (!first && !presets.some((p) => p.name === wanted))) {
      first = [preset, button];
    }
  }
  if (first) select(...first);
}

main().catch((err) => { caption.textContent = `could not load presets: ${err}`; });
