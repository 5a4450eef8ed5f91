// Placeholder entry point: the app shell replaces this.
const app = document.querySelector<HTMLElement>('#app');
if (app) app.dataset.ready = 'true';
