// The bar between the preview and the editor: drag (or arrow keys) to give one more room. The
// width is remembered per browser.

const KEY = "toonlab.codeWidth";
const MIN = 320;

export function installSplitter(bar, layout) {
  const apply = (px) => {
    const max = layout.clientWidth - 300 - (parseFloat(getComputedStyle(layout).getPropertyValue("--side")) || 264);
    const width = Math.round(Math.max(MIN, Math.min(max, px)));
    layout.style.setProperty("--code", `${width}px`);
    // A focusable separator carries its position (ARIA): the editor's width in pixels.
    bar.setAttribute("aria-valuemin", String(MIN));
    bar.setAttribute("aria-valuemax", String(Math.max(MIN, Math.round(max))));
    bar.setAttribute("aria-valuenow", String(width));
    bar.setAttribute("aria-valuetext", `editor ${width} px wide`);
    return width;
  };
  const saved = Number(localStorage.getItem(KEY));
  if (saved) apply(saved);
  else bar.setAttribute("aria-valuenow", String(Math.round(layout.lastElementChild.getBoundingClientRect().width)));
  const current = () => layout.lastElementChild.getBoundingClientRect().width;
  bar.addEventListener("pointerdown", (e) => {
    bar.setPointerCapture(e.pointerId);
    bar.classList.add("active");
    const startX = e.clientX;
    const startWidth = current();
    const move = (ev) => apply(startWidth - (ev.clientX - startX));
    const up = () => {
      bar.classList.remove("active");
      bar.removeEventListener("pointermove", move);
      localStorage.setItem(KEY, String(current()));
    };
    bar.addEventListener("pointermove", move);
    bar.addEventListener("pointerup", up, { once: true });
    bar.addEventListener("pointercancel", up, { once: true });
  });
  bar.addEventListener("keydown", (e) => {
    const step = e.shiftKey ? 80 : 20;
    if (e.key === "ArrowLeft") localStorage.setItem(KEY, String(apply(current() + step)));
    else if (e.key === "ArrowRight") localStorage.setItem(KEY, String(apply(current() - step)));
    else return;
    e.preventDefault();
  });
}
